fedec_add_test(NAME rosbag_test SOURCES bag_writer_test.cc DEPS fedec::rosbag)
fedec_add_test(NAME dataset_bag_test SOURCES dataset_bag_test.cc DEPS fedec::rosbag)
