fedec_add_subdirectories(base tensor nn models data embed fl net recording)
