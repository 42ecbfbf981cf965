add_subdirectory(fedec)
