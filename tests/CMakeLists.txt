# Unit tests mirror the source tree; integration tests start the real binaries.
include(GoogleTest)

# fedec_test_pch: the third-party headers nearly every test parses (GoogleTest, GoogleMock,
# Eigen, nlohmann json, fmt, spdlog), precompiled once and reused by each test binary
# (fedec_add_test). GCC only: GCC quietly parses the headers again where a test's flags do
# not match the header's, while Clang refuses; the exact-comparison audit force-includes
# its own header first, which a precompiled header does not allow.
if(FEDEC_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT FEDEC_FP_AUDIT)
  # An executable like the tests, so that it is compiled with their flags (-fPIE), which
  # GCC requires of a precompiled header's users.
  add_executable(fedec_test_pch pch/test_pch.cc)
  target_link_libraries(fedec_test_pch PRIVATE GTest::gmock GTest::gtest Eigen3::Eigen
                        nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)
  target_compile_definitions(fedec_test_pch PRIVATE
      FEDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FEDEC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_precompile_headers(fedec_test_pch PRIVATE
      <algorithm> <chrono> <cmath> <cstdint> <functional> <map> <memory> <optional>
      <string> <thread> <vector>
      <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <nlohmann/json.hpp> <fmt/format.h>
      <spdlog/spdlog.h>)
endif()
fedec_add_subdirectories(common proto_bin server robot tools integration fuzz bench deploy reliability
                         cross_arch)

# `numerics_tests`: only what `ctest -L numerics` runs (deploy/numerics.sh builds it in each
# instruction-set build), with the binaries those tests start.
get_property(numerics_targets GLOBAL PROPERTY FEDEC_NUMERICS_TARGETS)
add_custom_target(numerics_tests)
add_dependencies(numerics_tests ${numerics_targets} fedec fedec-server fedec-robot)
