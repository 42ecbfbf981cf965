fedec_add_test(NAME server_test
  SOURCES cluster_aggregator_test.cc fed_ec_round_test.cc federation_test.cc
          round_coordinator_test.cc server_config_test.cc metrics_test.cc metrics_http_test.cc
          upload_check_test.cc inproc_upload_test.cc connection_cap_test.cc crash_point_test.cc
          connection_deadline_test.cc worker_pool_test.cc
  DEPS fedec::server)
fedec_add_test(NAME event_loop_test SOURCES event_loop_test.cc DEPS fedec::server fedec::test_support)
fedec_add_test(NAME state_store_test
  SOURCES state_store_crash_test.cc state_store_test.cc state_store_batch_test.cc
          group_commit_test.cc
  DEPS fedec::server SQLite::SQLite3)
fedec_add_test(NAME state_store_power_loss_test
  SOURCES power_loss_sim.cc power_loss_vfs.cc state_store_power_loss_test.cc
  DEPS fedec::server SQLite::SQLite3)
