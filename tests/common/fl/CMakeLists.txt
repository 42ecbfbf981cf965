fedec_add_test(NAME fl_test
  SOURCES dbscan_test.cc eps_auto_test.cc metrics_test.cc update_validation_test.cc
          weighted_average_test.cc
  DEPS fedec::fl fmt::fmt)
