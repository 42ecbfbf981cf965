fedec_add_test(NAME dataset_bag_test SOURCES dataset_bag_test.cc dataset_bag_readback_test.cc
  DEPS fedec::rosbag fedec::recording)
