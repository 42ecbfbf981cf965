add_subdirectory(bench_fleet)
add_subdirectory(fedec)
