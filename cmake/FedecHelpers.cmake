# fedec_unity(<target>): compile the target's sources in batches of FEDEC_UNITY_BATCH files
# (CMake's unity build) when FEDEC_UNITY is on. Most of a fedec file's compile time goes to
# parsing and instantiating the same third-party headers (Eigen, OpenCV, nlohmann json,
# fmt) again; a batch does that once. The files of a batch share one translation unit, so
# two of them may not define the same name in an anonymous namespace (share one helper,
# e.g. common/base/stats.h, instead); a library whose files must says NO_UNITY. Libraries
# only: each test is its own small binary (their shared headers are precompiled instead,
# fedec_test_pch).
function(fedec_unity target)
  if(FEDEC_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON
                          UNITY_BUILD_BATCH_SIZE ${FEDEC_UNITY_BATCH})
  endif()
endfunction()

# fedec_add_library(NAME <target> ALIAS <ns::name> SOURCES ... [DEPS ...] [NO_UNITY])
#   A static library of one folder, with the repository root on its include path so that
#   every header is included by its path from the root ("common/base/status.h").
function(fedec_add_library)
  cmake_parse_arguments(ARG "NO_UNITY" "NAME;ALIAS" "SOURCES;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  if(NOT ARG_NO_UNITY)
    fedec_unity(${ARG_NAME})
  endif()
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
  if(ARG_ALIAS)
    add_library(${ARG_ALIAS} ALIAS ${ARG_NAME})
  endif()
endfunction()

set(FEDEC_EMULATOR_TIMEOUT_FACTOR 10 CACHE STRING
    "Test timeouts are multiplied by this under CMAKE_CROSSCOMPILING_EMULATOR")

# The test binaries whose results depend on floating-point rounding (the NN engine, the
# models, clustering and aggregation, codecs, the simulator, the planner, the experiment):
# they carry the ctest label `numerics`, and deploy/numerics.sh runs them under every
# instruction-set build (tests/numerics/README.md).
set(FEDEC_NUMERICS_TESTS nn_test models_test fl_test nav_test nav_eval_test sim_test embed_test
    experiment_test server_test proto_test data_test tensor_test robot_test)

# fedec_add_test(NAME <test binary> SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s])
#   One GoogleTest binary; every TEST in it becomes its own ctest entry.
function(fedec_add_test)
  # RESOURCE_LOCK: ctest runs no two tests holding the same lock at once (e.g. netns: a
  # VethNamespace reaps the namespaces of dead processes, which another test may have
  # left on purpose).
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT;RESOURCE_LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  # Under an emulator (the aarch64 cross build runs its tests in qemu-user, several times
  # slower than the host) every test gets FEDEC_EMULATOR_TIMEOUT_FACTOR times its time.
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${FEDEC_EMULATOR_TIMEOUT_FACTOR}")
  endif()
  if(ARG_NAME IN_LIST FEDEC_NUMERICS_TESTS)
    list(APPEND ARG_LABELS numerics)
    set_property(GLOBAL APPEND PROPERTY FEDEC_NUMERICS_TARGETS ${ARG_NAME})
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  if(FEDEC_FP_AUDIT)
    # tests/numerics/fp_exact_audit.h: records every exact floating-point comparison.
    target_compile_options(${ARG_NAME} PRIVATE
        -include ${PROJECT_SOURCE_DIR}/tests/numerics/fp_exact_audit.h)
    target_link_libraries(${ARG_NAME} PRIVATE Eigen3::Eigen fedec::tensor)
  endif()
  target_compile_definitions(${ARG_NAME} PRIVATE
      FEDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FEDEC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(TARGET fedec_test_pch)  # tests/CMakeLists.txt
    # The header was compiled with spdlog's and fmt's definitions, which a test must share
    # for GCC to accept it (CMake adds -Winvalid-pch, an error under FEDEC_WERROR).
    target_link_libraries(${ARG_NAME} PRIVATE fmt::fmt spdlog::spdlog Eigen3::Eigen
                          nlohmann_json::nlohmann_json)
    target_precompile_headers(${ARG_NAME} REUSE_FROM fedec_test_pch)
  endif()
  set(lock)
  if(ARG_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${ARG_NAME}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      PROPERTIES ${lock} TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
      DISCOVERY_TIMEOUT 60)
endfunction()

# fedec_add_subdirectories(<dir>...): adds each listed folder that has a CMakeLists.txt,
# so that folders can arrive one issue at a time without editing their parent.
macro(fedec_add_subdirectories)
  foreach(sub ${ARGN})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
      add_subdirectory(${sub})
    endif()
  endforeach()
endmacro()
