fedec_add_test(NAME nn_test
  SOURCES
    gradient_check.cc
    conv2d_test.cc
    conv_transpose2d_test.cc
    batch_norm2d_test.cc
    activations_test.cc
    shape_ops_test.cc
    linear_test.cc
    losses_test.cc
    optimizer_test.cc
    safetensors_test.cc
    flop_counter_test.cc
    simd_info_test.cc
  DEPS fedec::nn)
target_compile_options(nn_test PRIVATE -Wno-maybe-uninitialized)
