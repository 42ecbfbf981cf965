# Datasets: the sample type, the WayFAST-format reader and writer (FORMAT.md), splits.
fedec_add_library(NAME fedec_data ALIAS fedec::data
  SOURCES badgr_fields.cc csv.cc dataset.cc dataset_writer.cc png_header.cc sample_cache.cc
          split.cc
  DEPS fedec::base OpenCV::fedec)
