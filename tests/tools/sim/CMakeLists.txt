fedec_add_test(NAME sim_test
  SOURCES camera_test.cc fleet_test.cc labels_test.cc obstacle_test.cc robot_test.cc
          terrain_test.cc
  DEPS fedec::sim fedec::data nlohmann_json::nlohmann_json)
fedec_add_test(NAME raw_log_test SOURCES raw_log_test.cc
  DEPS fedec::raw_log fedec::recording_check fedec::recording fedec::data)
