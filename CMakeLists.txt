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

option(FEDEC_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(FEDEC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FEDEC_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(FEDEC_BUILD_TESTS "Build the unit and integration tests" ON)

add_compile_options(-Wall -Wextra)
if(FEDEC_WERROR)
  add_compile_options(-Werror)
endif()
if(FEDEC_NATIVE)
  add_compile_options(-march=native)
endif()
if(FEDEC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/FedecDependencies.cmake)
include(cmake/FedecHelpers.cmake)

add_subdirectory(common)
add_subdirectory(proto_bin)
add_subdirectory(server)
add_subdirectory(robot)
add_subdirectory(tools)

if(FEDEC_BUILD_TESTS)
  enable_testing()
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
