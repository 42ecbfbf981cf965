# fedec: Fed-EC federated learning for robot fleets on slow links.
cmake_minimum_required(VERSION 3.25)
project(fedec VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

# The instruction set every target is compiled for. The default is what `cmake --install`
# and the systemd units ship: x86-64-v3 (AVX2, FMA, BMI2: Intel Haswell and AMD Excavator
# or newer), so a binary built on one host runs on every robot of that class. A binary
# checks at start-up that its CPU has what it was built for (common/base/cpu_check.cc)
# and exits with a message instead of dying of SIGILL. `native` tunes for the build host
# (benchmarks); x86-64-v2 and x86-64 serve older CPUs; an empty value leaves the
# compiler's default (cross builds pass their own flags in the toolchain file).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(FEDEC_ARCH_DEFAULT "x86-64-v3")
else()
  set(FEDEC_ARCH_DEFAULT "")
endif()
set(FEDEC_ARCH "${FEDEC_ARCH_DEFAULT}" CACHE STRING
    "-march= for every target: x86-64-v3 (default), x86-64-v2, x86-64, native, or empty")
option(FEDEC_NATIVE "Shorthand for FEDEC_ARCH=native (tune for the build machine)" OFF)
option(FEDEC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FEDEC_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(FEDEC_BUILD_TESTS "Build the unit and integration tests" ON)
# Unity build of the libraries and a precompiled header for the tests: faster clean builds
# (docs/portability.md measures them); a unity batch recompiles all its files when one
# changes, so work on one library may want FEDEC_UNITY=OFF.
option(FEDEC_UNITY "Unity build of the libraries (faster clean builds)" ON)
option(FEDEC_PCH "Precompiled header of the tests' third-party headers (GCC)" ON)
set(FEDEC_UNITY_BATCH 8 CACHE STRING "Source files per unity batch (FEDEC_UNITY)")
option(FEDEC_FP_AUDIT "Record every exact floating-point comparison of the tests (tests/numerics)" OFF)

add_compile_options(-Wall -Wextra)
if(FEDEC_WERROR)
  add_compile_options(-Werror)
endif()
if(FEDEC_NATIVE)
  set(FEDEC_ARCH "native" CACHE STRING "" FORCE)
  set(FEDEC_NATIVE OFF CACHE BOOL "" FORCE)
endif()
if(FEDEC_ARCH)
  add_compile_options(-march=${FEDEC_ARCH})
endif()
message(STATUS "fedec: -march=${FEDEC_ARCH} (FEDEC_ARCH)")
if(FEDEC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # ccache caches a compile that uses a precompiled header (FEDEC_PCH) only with these
  # sloppiness settings; they are safe here because no precompiled header depends on
  # __DATE__/__TIME__ or on a definition that differs between the tests.
  set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_SLOPPINESS=pch_defines,time_macros
      "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/FedecDependencies.cmake)
include(cmake/FedecHelpers.cmake)

if(FEDEC_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(common)
add_subdirectory(proto_bin)
add_subdirectory(server)
add_subdirectory(robot)
# The test-support library (child processes, daemons under test, network namespaces) is
# used by the tests and by tools/' benches and experiment, so it comes before both.
add_subdirectory(tests/support)
add_subdirectory(tools)

if(FEDEC_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# `cmake --install build` places the binaries (in their folders), the systemd units with
# ExecStart pointing at the installed binaries, and the commented example configs.
file(GLOB FEDEC_UNITS ${PROJECT_SOURCE_DIR}/deploy/systemd/*.service)
foreach(unit ${FEDEC_UNITS})
  get_filename_component(unit_name ${unit} NAME)
  file(READ ${unit} unit_text)
  string(REPLACE "/usr/local/bin/" "${CMAKE_INSTALL_FULL_BINDIR}/" unit_text "${unit_text}")
  file(WRITE ${PROJECT_BINARY_DIR}/systemd/${unit_name} "${unit_text}")
  install(FILES ${PROJECT_BINARY_DIR}/systemd/${unit_name} DESTINATION lib/systemd/system)
endforeach()
install(FILES deploy/config/fedec-server.toml deploy/config/fedec-robot.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/fedec/examples)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/fedec)
