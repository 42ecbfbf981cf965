fedec_add_library(NAME fedec_net ALIAS fedec::net
  SOURCES backoff.cc socket.cc token_bucket.cc
  DEPS fedec::base)
