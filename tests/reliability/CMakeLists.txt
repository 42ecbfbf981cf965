# The reliability runner (RELIABILITY.md A-F): live fedec-server processes attacked,
# killed and starved; prints the "Figures to report". ctest runs the fast mode; the long
# mode is `build/tests/reliability/fedec_reliability --long` (docs/reliability.md).
add_executable(fedec_reliability
    main.cc report.cc raw_wire.cc workload.cc bad_frames.cc connection_flood.cc
    suite_bad_input.cc
    suite_crash_points.cc upload_child.cc
    suite_security.cc suite_poisoning.cc suite_robust_rules.cc
    suite_faults.cc fault_proxy.cc delay_line.cc suite_soak.cc
    suite_network.cc suite_packet_loss.cc suite_latency.cc suite_fuzz_live.cc
    suite_systemd.cc suite_watchdog.cc suite_refusal.cc suite_outage.cc
    suite_fd_limit.cc)
target_include_directories(fedec_reliability PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fedec_reliability PRIVATE FEDEC_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           FEDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fedec_reliability PRIVATE fedec::test_support fedec::proto fedec::models
                      fedec::fl fedec::net nlohmann_json::nlohmann_json ZLIB::ZLIB)
add_dependencies(fedec_reliability fedec-server fedec-robot fedec)

add_test(NAME reliability.fast_suite_passes COMMAND fedec_reliability
         --json ${CMAKE_CURRENT_BINARY_DIR}/reliability_fast.json)
set_tests_properties(reliability.fast_suite_passes PROPERTIES TIMEOUT 400 RESOURCE_LOCK netns)

# C8: fsync/fdatasync fail with EIO while a trigger file exists (LD_PRELOAD).
add_library(fail_fsync_shim MODULE fail_fsync_shim.c)
target_link_libraries(fail_fsync_shim PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(fedec_reliability fail_fsync_shim)

# The fault proxy's delay line (F3 latency), on a FakeClock.
fedec_add_test(NAME delay_line_test SOURCES delay_line.cc delay_line_test.cc DEPS fedec::base)
target_include_directories(delay_line_test PRIVATE ${PROJECT_SOURCE_DIR})
