# The systemd units: verified with the built binaries in place of the installed ones.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  add_test(NAME deploy.systemd_units_verify_cleanly_and_are_hardened
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd_units_test.sh
                   ${PROJECT_SOURCE_DIR}/deploy/systemd ${PROJECT_BINARY_DIR})
  set_tests_properties(deploy.systemd_units_verify_cleanly_and_are_hardened
                       PROPERTIES TIMEOUT 120)
endif()
add_test(NAME deploy.key_files_are_private_and_refused_when_readable_by_others
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/key_files_test.sh
                 ${PROJECT_SOURCE_DIR}/deploy/systemd ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.key_files_are_private_and_refused_when_readable_by_others
                     PROPERTIES TIMEOUT 120)

# E5 without a running systemd: the restart and start-limit policy of every unit.
if(SYSTEMD_ANALYZE)
  add_test(NAME deploy.systemd_units_restart_and_stop_crash_loops
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd_restart_policy_test.sh
                   ${PROJECT_SOURCE_DIR}/deploy/systemd)
  set_tests_properties(deploy.systemd_units_restart_and_stop_crash_loops PROPERTIES TIMEOUT 60)
endif()
