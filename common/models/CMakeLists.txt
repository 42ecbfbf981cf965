# fedec::models: the WayFAST and BADGR networks on fedec::nn, their presets, the batch
# builder (normalisation and augmentation of data::Samples) and the training loop.
fedec_add_library(NAME fedec_models ALIAS fedec::models
  SOURCES
    model.cc
    blocks.cc
    wayfast.cc
    badgr.cc
    presets.cc
    batch_builder.cc
    trainer.cc
  DEPS fedec::nn fedec::base fedec::tensor fedec::data OpenCV::fedec)
# GCC 12: false -Wmaybe-uninitialized in Eigen AVX-512 and -Wrestrict in std::string +.
target_compile_options(fedec_models PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-restrict>)
