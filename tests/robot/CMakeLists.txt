fedec_add_test(NAME robot_test SOURCES retry_policy_test.cc robot_config_test.cc update_encoder_test.cc
  robot_state_test.cc
  DEPS fedec::robot)
# The daemon against an in-process fedec-server, on a fake clock (each test in its own
# process: both daemons stop on the process-wide shutdown flag).
fedec_add_test(NAME robot_daemon_test SOURCES robot_daemon_test.cc
  DEPS fedec::robot fedec::server fedec::data TIMEOUT 180)
add_subdirectory(nav)
