fedec_add_test(NAME nav_eval_test
  SOURCES adaptation_test.cc cluster_round_test.cc collision_quality_test.cc
          model_trial_test.cc nav_trial_test.cc obstacle_prediction_test.cc
          prediction_audit_test.cc travel_time_bound_test.cc trial_driver_test.cc
  DEPS fedec::nav_eval)
