# Policy of the server: configuration, round coordination, cluster registry, state store.
fedec_add_library(NAME fedec_server ALIAS fedec::server
  SOURCES round_coordinator.cc server_config.cc
  DEPS fedec::common fedec::proto)

add_executable(fedec-server main.cc)
target_link_libraries(fedec-server PRIVATE fedec::server)
install(TARGETS fedec-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
