# fedec::models: the WayFAST and BADGR networks on fedec::nn and their presets.
fedec_add_library(NAME fedec_models ALIAS fedec::models
  SOURCES
    model.cc
    blocks.cc
    wayfast.cc
    badgr.cc
    presets.cc
  DEPS fedec::nn fedec::base fedec::tensor fedec::data ${OpenCV_LIBS})
# GCC 12: false -Wmaybe-uninitialized in Eigen AVX-512 and -Wrestrict in std::string +.
target_compile_options(fedec_models PRIVATE -Wno-maybe-uninitialized -Wno-restrict)
