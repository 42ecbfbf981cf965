add_subdirectory(experiment)
add_subdirectory(fedec)
