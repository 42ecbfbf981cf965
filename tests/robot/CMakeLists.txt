fedec_add_test(NAME robot_test SOURCES robot_config_test.cc DEPS fedec::robot)
add_subdirectory(nav)
