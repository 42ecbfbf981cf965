fedec_add_library(NAME fedec_rosbag ALIAS fedec::rosbag
  SOURCES bag_writer.cc ros_messages.cc
  DEPS fedec::base)
