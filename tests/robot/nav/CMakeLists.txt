fedec_add_test(NAME nav_test
  SOURCES badgr_scorer_test.cc candidate_risk_test.cc collision_memory_test.cc
          control_sequence_test.cc cost_to_go_test.cc geodesy_test.cc
          ground_projection_test.cc kinodynamics_test.cc mpc_test.cc nav_model_test.cc
          sampling_planner_test.cc sparse_ldlt_test.cc stall_recovery_test.cc
          trajectory_cost_test.cc traversability_map_test.cc wayfast_predictor_test.cc
  DEPS fedec::nav fedec::sim)
