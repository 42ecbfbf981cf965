add_subdirectory(bench_fleet)
add_subdirectory(bench_upload)
add_subdirectory(experiment)
add_subdirectory(fedec)
