fedec_add_test(NAME proto_test
  SOURCES blob_format_test.cc blob_stream_test.cc frame_test.cc malformed_frame_test.cc message_codec_test.cc
          key_files_test.cc session_test.cc sha256_test.cc update_codec_test.cc upload_test.cc
  DEPS fedec::proto)
# A1/A6 with a malloc hook: its own binary, as largest_allocation.cc interposes malloc.
fedec_add_test(NAME alloc_cap_test
  SOURCES alloc_cap_test.cc largest_allocation.cc ${PROJECT_SOURCE_DIR}/tests/reliability/raw_wire.cc
  DEPS fedec::proto)
