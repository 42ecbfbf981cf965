# Navigation: the kinodynamic model, the traversability map and its ground projection,
# the Gauss-Newton MPC on CHOLMOD, the sampling planner for BADGR, and GPS geodesy.
fedec_add_library(NAME fedec_nav ALIAS fedec::nav
  SOURCES control_sequence.cc geodesy.cc ground_projection.cc kinodynamics.cc mpc.cc
          sampling_planner.cc sparse_ldlt.cc trajectory_cost.cc traversability_map.cc
  DEPS fedec::common Eigen3::Eigen SuiteSparse::fedec)
