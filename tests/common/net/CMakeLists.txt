fedec_add_test(NAME net_test
  SOURCES backoff_test.cc socket_test.cc token_bucket_test.cc
  DEPS fedec::net)
