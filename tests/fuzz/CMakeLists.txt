# Fuzz targets (RELIABILITY.md B1, B2). Each target's LLVMFuzzerTestOneInput is built two
# ways:
#  - <name>_replay, with any compiler, a driver that replays the committed corpus under
#    ctest on every run;
#  - <name>_fuzz, only with clang: libFuzzer + ASan + UBSan, with the proto_bin sources it
#    exercises compiled into it with coverage instrumentation. Run it by hand, e.g.
#      build/tests/fuzz/frame_decoder_fuzz -max_total_time=60 -malloc_limit_mb=512 \
#          -rss_limit_mb=2048 -timeout=25 /tmp/corpus tests/fuzz/corpus/frame_decoder
set(FEDEC_FUZZ_TARGETS frame_decoder blob_decoder blob_stream)
set(FEDEC_FUZZ_PROTO_SOURCES
    byte_io.cc blob_format.cc blob_stream.cc byte_shuffle.cc frame.cc frame_cipher.cc frame_decoder.cc
    half_float.cc message.cc message_codec.cc sha256.cc tensor_codec.cc zlib_codec.cc)
list(TRANSFORM FEDEC_FUZZ_PROTO_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/proto_bin/)

foreach(target ${FEDEC_FUZZ_TARGETS})
  add_executable(${target}_replay ${target}_fuzz.cc fuzz_replay_main.cc)
  target_link_libraries(${target}_replay PRIVATE fedec::proto)
  add_test(NAME fuzz.${target}_corpus_replays_cleanly
           COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz.${target}_corpus_replays_cleanly PROPERTIES TIMEOUT 60)

  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_executable(${target}_fuzz ${target}_fuzz.cc ${FEDEC_FUZZ_PROTO_SOURCES})
    target_compile_options(${target}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
                                                  -fno-sanitize-recover=undefined -g
                                                  -fno-omit-frame-pointer)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${target}_fuzz PRIVATE fedec::base fedec::tensor ZLIB::ZLIB
                                                 PkgConfig::SODIUM OpenSSL::Crypto)
  endif()
endforeach()

add_executable(make_fuzz_seeds make_fuzz_seeds.cc)
target_link_libraries(make_fuzz_seeds PRIVATE fedec::proto)

# server_session (B1 behind a valid key): the server's session and connection code over a
# socketpair, the target playing an authenticated robot (see server_session_fuzz.cc).
add_executable(server_session_replay server_session_fuzz.cc fuzz_replay_main.cc
               ${PROJECT_SOURCE_DIR}/tests/reliability/raw_wire.cc)
target_link_libraries(server_session_replay PRIVATE fedec::server fedec::proto)
add_test(NAME fuzz.server_session_corpus_replays_cleanly
         COMMAND server_session_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/server_session)
set_tests_properties(fuzz.server_session_corpus_replays_cleanly PROPERTIES TIMEOUT 60)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Instrument every proto_bin and server source the session runs through.
  get_target_property(FEDEC_FUZZ_ALL_PROTO fedec_proto SOURCES)
  get_target_property(FEDEC_FUZZ_ALL_SERVER fedec_server SOURCES)
  list(TRANSFORM FEDEC_FUZZ_ALL_PROTO PREPEND ${PROJECT_SOURCE_DIR}/proto_bin/)
  list(TRANSFORM FEDEC_FUZZ_ALL_SERVER PREPEND ${PROJECT_SOURCE_DIR}/server/)
  add_executable(server_session_fuzz server_session_fuzz.cc
                 ${PROJECT_SOURCE_DIR}/tests/reliability/raw_wire.cc
                 ${FEDEC_FUZZ_ALL_PROTO} ${FEDEC_FUZZ_ALL_SERVER})
  target_compile_options(server_session_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
                                                     -fno-sanitize-recover=undefined -g
                                                     -fno-omit-frame-pointer)
  target_link_options(server_session_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(server_session_fuzz PRIVATE fedec::base fedec::tensor fedec::net
                        fedec::fl fedec::models SQLite::SQLite3 ZLIB::ZLIB PkgConfig::SODIUM
                        OpenSSL::Crypto nlohmann_json::nlohmann_json)
endif()
