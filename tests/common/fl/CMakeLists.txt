fedec_add_test(NAME fl_test
  SOURCES cluster_identity_test.cc dbscan_test.cc eps_auto_test.cc eps_gap_test.cc eps_silhouette_test.cc metrics_test.cc update_validation_test.cc update_validator_test.cc
          robust_aggregation_test.cc weighted_average_test.cc
  DEPS fedec::fl fmt::fmt)
