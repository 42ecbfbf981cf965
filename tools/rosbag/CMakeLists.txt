# Bags for the benches: a dataset's frames as the ROS 1 bag a robot records, written with
# Debian's rosbag_storage through common/recording's adapter.
fedec_add_library(NAME fedec_rosbag ALIAS fedec::rosbag
  SOURCES dataset_bag.cc
  DEPS fedec::base fedec::data fedec::recording)
