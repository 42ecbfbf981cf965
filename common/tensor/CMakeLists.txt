fedec_add_library(NAME fedec_tensor ALIAS fedec::tensor
  SOURCES model_state.cc
  DEPS fedec::base)
