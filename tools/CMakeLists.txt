# The evaluation wing: the synthetic world, bag writing for benches, the navigation trials,
# the benches, the experiment and the `fedec` command. It uses the product; the product
# never uses it.
add_subdirectory(sim)
add_subdirectory(rosbag)
add_subdirectory(recording_check)
add_subdirectory(nav)
add_subdirectory(bench_fleet)
add_subdirectory(bench_upload)
add_subdirectory(experiment)
add_subdirectory(fedec)
