fedec_add_test(NAME embed_test
  SOURCES embedder_test.cc imagestats_embedder_test.cc onnx_embedder_test.cc separation_test.cc
  DEPS fedec::embed fedec::sim fedec::data
  TIMEOUT 300)
add_test(NAME cli.fedec_synth_then_embed
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/synth_embed_cli_test.sh $<TARGET_FILE:fedec>)
set_tests_properties(cli.fedec_synth_then_embed PROPERTIES TIMEOUT 120)
