# Navigation trials in the synthetic world (evaluation): the closed-loop trial and its
# driver, the oracles (the world's true traversability, collisions), the travel-time
# bound, the adaptation scenario and its Fed-EC round, and the trial figures.
fedec_add_library(NAME fedec_nav_eval ALIAS fedec::nav_eval
  SOURCES adaptation.cc cluster_round.cc collision_oracle.cc collision_quality.cc
          nav_trial.cc obstacle_prediction.cc oracle_traversability.cc prediction_audit.cc
          run_samples.cc travel_time_bound.cc trial_driver.cc trial_png.cc
  DEPS fedec::nav fedec::sim fedec::common fedec::proto fedec::server fedec::robot
       Eigen3::Eigen nlohmann_json::nlohmann_json OpenCV::fedec)
