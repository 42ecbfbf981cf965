# `fedec bench upload`'s mechanism: an in-process fedec-server, the pipelined uplink, the
# folder archive, the tbf namespace and the report.
fedec_add_library(NAME fedec_bench_upload ALIAS fedec::bench_upload
  SOURCES bench_server.cc codec_costs.cc folder_archive.cc link_pipeline.cc setup_round.cc
          upload_report.cc
  DEPS fedec::server fedec::proto fedec::test_support ZLIB::ZLIB nlohmann_json::nlohmann_json)
