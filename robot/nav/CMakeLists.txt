# The navigation planner core (product): the kinodynamic model, the traversability map and
# its ground projection, the Gauss-Newton MPC on CHOLMOD, the sampling planner for BADGR,
# GPS geodesy, and trained models as predictors and scorers. The trials that drive it in
# the synthetic world live in tools/nav.
fedec_add_library(NAME fedec_nav ALIAS fedec::nav
  SOURCES badgr_scorer.cc candidate_risk.cc collision_memory.cc control_sequence.cc
          cost_to_go.cc geodesy.cc ground_projection.cc kinodynamics.cc mpc.cc nav_model.cc
          sampling_planner.cc sparse_ldlt.cc stall_recovery.cc trajectory_cost.cc
          traversability_map.cc wayfast_predictor.cc
  DEPS fedec::base fedec::tensor fedec::models fedec::proto Eigen3::Eigen
       SuiteSparse::fedec OpenCV::fedec)
