fedec_add_test(NAME rosbag_test SOURCES bag_writer_test.cc DEPS fedec::rosbag)
