fedec_add_test(NAME recording_check_test SOURCES validation_mix_test.cc
  DEPS fedec::recording_check fedec::experiment fedec::data OpenCV::fedec)
