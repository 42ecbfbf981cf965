# `fedec experiment`: Local / Central / FedAvg / Fed-EC side by side on one fleet folder,
# the robots simulated with fedec-robot's training and update encoding, the server's
# real Federation in process (or fedec-server and fedec-robot daemons over loopback),
# and the report.
fedec_add_library(NAME fedec_experiment ALIAS fedec::experiment
  SOURCES fleet_manifest.cc robot_data.cc union_source.cc robot_training.cc
          baseline_runs.cc inproc_link.cc subset_folder.cc
          daemon_federation.cc federated_run.cc cfl_partition.cc clustered_fl_run.cc
          experiment.cc experiment_fleet.cc experiment_fl.cc experiment_sweeps.cc experiment_clustering.cc
          mode_checkpoint.cc
          pca.cc chart.cc figures.cc result_json.cc report_markdown.cc seed_summary.cc
  DEPS fedec::server fedec::robot fedec::common fedec::proto fedec::fl fedec::models
       fedec::test_support
       fedec::data fedec::embed nlohmann_json::nlohmann_json Eigen3::Eigen OpenCV::fedec)
# GCC 12: false -Wmaybe-uninitialized in Eigen's AVX-512 kernels (as common/fl, models).
set_source_files_properties(pca.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
