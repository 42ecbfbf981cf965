// The one source of fedec_test_pch (tests/CMakeLists.txt): CMake compiles the tests'
// precompiled header beside it, and each test binary reuses that header. It defines nothing.
