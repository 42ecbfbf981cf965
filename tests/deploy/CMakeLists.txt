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

# DESIGN.md section 2's one-way rule: no product target (common, proto_bin, server, robot)
# includes or links an evaluation one (tools, tests). The checker configures the tree
# into a temporary folder and reads CMake's target graph (nothing is compiled); its own
# test plants each kind of violation in fixture trees and expects it to be caught.
find_program(FEDEC_PYTHON3 python3)
if(NOT FEDEC_PYTHON3)
  set(FEDEC_PYTHON3 python3)  # The tests then fail, saying so, rather than vanish.
endif()
add_test(NAME deploy.layering_product_never_uses_evaluation
         COMMAND ${FEDEC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 ${PROJECT_SOURCE_DIR} --cmake-arg=-DFEDEC_BUILD_TESTS=ON)
set_tests_properties(deploy.layering_product_never_uses_evaluation PROPERTIES TIMEOUT 180)
add_test(NAME deploy.layering_checker_catches_planted_violations
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py)
set_property(TEST deploy.layering_checker_catches_planted_violations PROPERTY
    ENVIRONMENT PYTHON3=${FEDEC_PYTHON3})
set_tests_properties(deploy.layering_checker_catches_planted_violations PROPERTIES
    TIMEOUT 180)
