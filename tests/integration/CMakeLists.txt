# Integration tests: real daemons on loopback, driven through a fake systemd.
# The real fedec-server on loopback (needs the binary built first).
fedec_add_test(NAME server_daemon_test SOURCES server_daemon_test.cc
               DEPS fedec::test_support fedec::proto fedec::models nlohmann_json::nlohmann_json
               TIMEOUT 120)
add_dependencies(server_daemon_test fedec-server)

# The whole federation: fedec synth, keygen, fedec-server and fedec-robot processes.
fedec_add_test(NAME federation_e2e_test SOURCES federation_e2e_test.cc
               DEPS fedec::test_support fedec::proto nlohmann_json::nlohmann_json
               TIMEOUT 600)
add_dependencies(federation_e2e_test fedec-server fedec-robot fedec)

# The /metrics endpoint of a live fedec-server, scraped over HTTP.
fedec_add_test(NAME metrics_endpoint_test SOURCES metrics_endpoint_test.cc
               DEPS fedec::test_support fedec::proto fedec::models fedec::net TIMEOUT 120)
add_dependencies(metrics_endpoint_test fedec-server)
