# Integration tests: real daemons on loopback, driven through a fake systemd.
add_library(fedec_test_daemon STATIC daemon_process.cc)
target_include_directories(fedec_test_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fedec_test_daemon PUBLIC fedec::base)

fedec_add_test(NAME daemon_process_test SOURCES daemon_process_test.cc
               DEPS fedec_test_daemon)

# The real fedec-server on loopback (needs the binary built first).
fedec_add_test(NAME server_daemon_test SOURCES server_daemon_test.cc
               DEPS fedec_test_daemon fedec::proto fedec::models nlohmann_json::nlohmann_json
               TIMEOUT 120)
add_dependencies(server_daemon_test fedec-server)

# The whole federation: fedec synth, keygen, fedec-server and fedec-robot processes.
fedec_add_test(NAME federation_e2e_test SOURCES federation_e2e_test.cc
               DEPS fedec_test_daemon fedec::proto nlohmann_json::nlohmann_json
               TIMEOUT 600)
add_dependencies(federation_e2e_test fedec-server fedec-robot fedec)

# The /metrics endpoint of a live fedec-server, scraped over HTTP.
fedec_add_test(NAME metrics_endpoint_test SOURCES metrics_endpoint_test.cc
               DEPS fedec_test_daemon fedec::proto fedec::models fedec::net TIMEOUT 120)
add_dependencies(metrics_endpoint_test fedec-server)
