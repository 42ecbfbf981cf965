# tools/scripts/long_functions.py: its function finder on a fixture, then the ratchet on the
# tree (no function over 60 lines outside tests, but those listed in long_functions_allowed.txt).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME tools.long_functions_finds_and_keeps_functions_short
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/long_functions_test.sh ${PROJECT_SOURCE_DIR}
                   ${Python3_EXECUTABLE})
  set_tests_properties(tools.long_functions_finds_and_keeps_functions_short
                       PROPERTIES TIMEOUT 60)
endif()
