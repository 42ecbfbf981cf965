# fedec_ros1bag: the adapter to Debian's ROS 1 bag library, compiled as C++17 because the
# generated ROS message headers do not compile as C++20 (cmake/FedecDependencies.cmake).
fedec_add_library(NAME fedec_ros1bag ALIAS fedec::ros1bag
  SOURCES ros1_bag.cc
  DEPS fedec::base fmt::fmt)
target_link_libraries(fedec_ros1bag PRIVATE ROS1::rosbag_storage)
set_target_properties(fedec_ros1bag PROPERTIES CXX_STANDARD 17)

# fedec_recording: a robot's own recordings (ROS 1 bags) to WayFAST/BADGR datasets.
fedec_add_library(NAME fedec_recording ALIAS fedec::recording
  SOURCES image_decode.cc trajectory.cc traction_mhe.cc camera_model.cc path_labels.cc
          badgr_columns.cc motion_log.cc traction_track.cc bag_import.cc import_manifest.cc
  DEPS fedec::ros1bag fedec::base fedec::data Eigen3::Eigen OpenCV::fedec)
