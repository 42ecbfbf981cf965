fedec_add_library(NAME fedec_rosbag ALIAS fedec::rosbag
  SOURCES bag_writer.cc dataset_bag.cc ros_messages.cc
  DEPS fedec::base fedec::data)
