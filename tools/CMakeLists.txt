add_subdirectory(bench_upload)
add_subdirectory(fedec)
