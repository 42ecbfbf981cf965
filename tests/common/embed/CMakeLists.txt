fedec_add_test(NAME embed_test
  SOURCES embedder_test.cc imagestats_embedder_test.cc onnx_embedder_test.cc separation_test.cc
  DEPS fedec::embed fedec::sim fedec::data
  TIMEOUT 300)
