# Policy of the server: configuration, round coordination, cluster registry, state store.
fedec_add_library(NAME fedec_server ALIAS fedec::server
  SOURCES cluster_aggregator.cc connection_cap.cc connection_handler.cc connection_deadline.cc event_loop.cc robot_connection.cc worker_pool.cc fed_ec_round.cc federation.cc federation_round.cc group_commit.cc metrics.cc metrics_http.cc
          crash_point.cc round_coordinator.cc server_daemon.cc
          server_config.cc
          inproc_upload.cc state_store.cc state_store_batch.cc state_store_generation.cc state_store_recovery.cc upload_check.cc
  DEPS fedec::common fedec::proto fedec::fl fedec::models SQLite::SQLite3 PkgConfig::SODIUM)

add_executable(fedec-server main.cc)
target_link_libraries(fedec-server PRIVATE fedec::server fedec::cpu_check)
install(TARGETS fedec-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
