# The simulated fleet and the measured server process behind `fedec bench fleet`.
fedec_add_library(NAME fedec_bench_fleet ALIAS fedec::bench_fleet
  SOURCES fleet_sim.cc
  DEPS fedec::common fedec::proto fedec::robot fedec::models fedec::test_support)
