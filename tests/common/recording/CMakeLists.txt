fedec_add_test(NAME ros1_bag_test SOURCES ros1_bag_test.cc DEPS fedec::ros1bag)
fedec_add_test(NAME recording_test
  SOURCES image_decode_test.cc trajectory_test.cc traction_mhe_test.cc camera_model_test.cc
          path_labels_test.cc badgr_columns_test.cc bag_import_test.cc import_manifest_test.cc
          motion_log_test.cc traction_track_test.cc
  DEPS fedec::recording)
add_test(NAME recording.daemons_link_no_ros_libraries
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemons_link_no_ros_test.sh
                 $<TARGET_FILE:fedec> $<TARGET_FILE:fedec-robot> $<TARGET_FILE:fedec-server>)
