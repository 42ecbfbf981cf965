# tools/scripts/table3.sh (the Table III runner and its report) on the real fedec binary.
add_test(NAME tools.table3_runs_cells_resumes_and_reports
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/table3_test.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:fedec>)
set_tests_properties(tools.table3_runs_cells_resumes_and_reports PROPERTIES TIMEOUT 300)
