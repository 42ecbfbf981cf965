fedec_add_test(NAME robot_test SOURCES retry_policy_test.cc robot_config_test.cc update_encoder_test.cc
  DEPS fedec::robot)
add_subdirectory(nav)
