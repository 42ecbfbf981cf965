# Cross-architecture golden sets (golden_cases.h): a writer run once per architecture and
# the test that checks every committed set against this build.
add_library(fedec_cross_arch_cases STATIC golden_cases.cc)
target_include_directories(fedec_cross_arch_cases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fedec_cross_arch_cases PUBLIC fedec::proto fedec::tensor)
# The case table leaves trailing members to their defaults on purpose (CI builds with
# -Werror, where GCC flags each as a missing initializer).
target_compile_options(fedec_cross_arch_cases PRIVATE -Wno-missing-field-initializers)

add_executable(make_cross_arch_golden make_cross_arch_golden.cc)
target_link_libraries(make_cross_arch_golden PRIVATE fedec_cross_arch_cases fedec::base)

fedec_add_test(NAME cross_arch_golden_test SOURCES cross_arch_golden_test.cc
  DEPS fedec_cross_arch_cases fedec::base)
