fedec_add_test(NAME bench_fleet_test
  SOURCES bench_fleet_run_test.cc
  DEPS fedec::bench_fleet nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(bench_fleet_test fedec fedec-server)
