# Embedders: the fixed function f whose dataset mean V_r Fed-EC clusters robots by.
fedec_add_library(NAME fedec_embed ALIAS fedec::embed
  SOURCES embedder.cc imagestats_embedder.cc onnx_embedder.cc
  DEPS fedec::base fedec::data OpenCV::fedec)
