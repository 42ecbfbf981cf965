fedec_add_test(NAME bench_upload_test
  SOURCES codec_costs_test.cc folder_archive_test.cc link_pipeline_test.cc upload_report_test.cc
  DEPS fedec::bench_upload ZLIB::ZLIB)
