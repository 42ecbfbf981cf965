fedec_add_test(NAME server_test SOURCES server_config_test.cc DEPS fedec::server)
