fedec_add_test(NAME base_test
  SOURCES check_test.cc clock_test.cc config_test.cc files_test.cc log_test.cc
          net_address_test.cc service_notifier_test.cc shutdown_test.cc status_test.cc
          statusor_test.cc descriptors_test.cc allocator_policy_test.cc
          cpu_check_test.cc shell_command_test.cc stats_test.cc
  DEPS fedec::base)

# The start-up CPU check end to end, on a program built for more than this CPU may have.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_executable(cpu_check_probe cpu_check_probe.cc
                 ${PROJECT_SOURCE_DIR}/common/base/cpu_features_built.cc)
  target_compile_options(cpu_check_probe PRIVATE -march=x86-64-v4)
  target_compile_definitions(cpu_check_probe PRIVATE FEDEC_BUILT_FOR_ARCH="x86-64-v4")
  target_link_libraries(cpu_check_probe PRIVATE fedec::cpu_check fedec::base)
  add_test(NAME cpu_check.binary_built_for_avx512_runs_or_explains_instead_of_sigill
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cpu_check_probe_test.sh
                   $<TARGET_FILE:cpu_check_probe>)
  set_tests_properties(cpu_check.binary_built_for_avx512_runs_or_explains_instead_of_sigill
                       PROPERTIES TIMEOUT 30)
endif()
