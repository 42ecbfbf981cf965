fedec_add_test(NAME server_test
  SOURCES round_coordinator_test.cc server_config_test.cc
  DEPS fedec::server)
