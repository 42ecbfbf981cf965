# `fedec`: one tool with subcommands (synth, embed, experiment, bench ..., keygen, ...).
# Each subcommand lives in its own file and is listed once in commands.cc.
# Every *_command.cc is a subcommand; list it in commands.cc.
file(GLOB FEDEC_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cc)
add_executable(fedec main.cc commands.cc synthetic_batch.cc ${FEDEC_COMMAND_SOURCES})
target_link_libraries(fedec PRIVATE fedec::cpu_check fedec::server fedec::robot fedec::common fedec::sim
                                    fedec::proto
                                    nlohmann_json::nlohmann_json Eigen3::Eigen
                                    OpenCV::fedec ZLIB::ZLIB SQLite::SQLite3
                                    PkgConfig::SODIUM)
target_compile_definitions(fedec PRIVATE FEDEC_VERSION="${PROJECT_VERSION}")
install(TARGETS fedec RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_link_libraries(fedec PRIVATE fedec::nav fedec::nav_eval)  # bench mpc, nav
target_link_libraries(fedec PRIVATE fedec::bench_fleet)  # bench fleet
target_link_libraries(fedec PRIVATE fedec::bench_upload fedec::rosbag)  # bench upload
target_link_libraries(fedec PRIVATE fedec::experiment)  # experiment
target_link_libraries(fedec PRIVATE fedec::recording)  # import
target_link_libraries(fedec PRIVATE fedec::recording_check fedec::raw_log)  # compare-labels, synth --raw-bags
