// The one source of fedec_test_pch (tests/CMakeLists.txt): CMake compiles the tests'
// precompiled header beside it, and each test binary reuses that header. An empty program.
int main() { return 0; }
