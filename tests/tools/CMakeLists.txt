# The binaries' command-line contracts, checked on the built executables.
add_test(NAME cli.fedec_help_lists_commands COMMAND $<TARGET_FILE:fedec> --help)
set_tests_properties(cli.fedec_help_lists_commands PROPERTIES
    PASS_REGULAR_EXPRESSION "Commands:.*version")
add_test(NAME cli.fedec_server_help_lists_flags COMMAND $<TARGET_FILE:fedec-server> --help)
set_tests_properties(cli.fedec_server_help_lists_flags PROPERTIES
    PASS_REGULAR_EXPRESSION "--listen.*--state-dir.*--keys.*--expected-robots.*--min-robots.*--round-deadline-s.*--eps.*--min-pts.*--model")
add_test(NAME cli.fedec_robot_help_lists_flags COMMAND $<TARGET_FILE:fedec-robot> --help)
set_tests_properties(cli.fedec_robot_help_lists_flags PROPERTIES
    PASS_REGULAR_EXPRESSION "--id.*--key-file.*--server.*--data.*--state-dir.*--model.*--embedder.*--local-epochs.*--batch.*--rounds.*--upload-mbps.*--codec.*--join")
add_test(NAME cli.fedec_unknown_command_fails COMMAND $<TARGET_FILE:fedec> frobnicate)
set_tests_properties(cli.fedec_unknown_command_fails PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.fedec_server_bad_flag_names_value
         COMMAND $<TARGET_FILE:fedec-server> --min-pts 0)
set_tests_properties(cli.fedec_server_bad_flag_names_value PROPERTIES
    PASS_REGULAR_EXPRESSION "flag --min-pts: key 'min_pts' = 0 is out of range")
fedec_add_subdirectories(sim rosbag nav recording_check)
fedec_add_subdirectories(bench_upload)
fedec_add_subdirectories(experiment)
fedec_add_subdirectories(bench_fleet)
fedec_add_subdirectories(table3)
add_test(NAME cli.fedec_import_help_lists_flags COMMAND $<TARGET_FILE:fedec> import --help)
set_tests_properties(cli.fedec_import_help_lists_flags PROPERTIES
    PASS_REGULAR_EXPRESSION "--out.*--append.*--topics-color.*--topics-depth.*--topics-pose.*--topics-command.*--topics-collision.*--camera-fx")
add_test(NAME cli.fedec_import_names_the_missing_camera_keys
         COMMAND $<TARGET_FILE:fedec> import --out /nonexistent --camera-fx 100 x.bag)
set_tests_properties(cli.fedec_import_names_the_missing_camera_keys PROPERTIES
    PASS_REGULAR_EXPRESSION "camera.width \\(--camera-width\\).*camera.fy \\(--camera-fy\\).*--config TOML")
add_test(NAME cli.fedec_import_example_config_parses
         COMMAND $<TARGET_FILE:fedec> import --config ${PROJECT_SOURCE_DIR}/deploy/config/fedec-import.toml --print-config)
set_tests_properties(cli.fedec_import_example_config_parses PROPERTIES
    PASS_REGULAR_EXPRESSION "pitch_deg = 12")
fedec_add_subdirectories(long_functions)
