fedec_add_test(NAME experiment_test
  SOURCES fleet_manifest_test.cc union_source_test.cc pca_test.cc chart_test.cc
          experiment_test.cc cfl_partition_test.cc seed_summary_test.cc
          mode_checkpoint_test.cc
  DEPS fedec::experiment fedec::sim OpenCV::fedec nlohmann_json::nlohmann_json
  TIMEOUT 300)
