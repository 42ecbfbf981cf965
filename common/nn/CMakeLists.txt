# fedec::nn: float32 NCHW tensors, layers with forward and backward, losses, optimizers
# and safetensors I/O, on Eigen. Parallelism is fedec's own thread pool (parallel.h) over
# the batch or the channels, inside each layer; Eigen's own GEMM threading is off
# (EIGEN_DONT_PARALLELIZE) so that every GEMM runs on the thread that called it.
fedec_add_library(NAME fedec_nn ALIAS fedec::nn
  SOURCES
    tensor.cc
    parallel.cc
    flop_counter.cc
    simd_info.cc
    random.cc
    im2col.cc
    conv2d.cc
    conv_transpose2d.cc
    batch_norm2d.cc
    activations.cc
    max_pool2d.cc
    shape_ops.cc
    linear.cc
    lstm.cc
    losses.cc
    optimizer.cc
    safetensors.cc
  DEPS fedec::base fedec::tensor Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(fedec_nn PRIVATE EIGEN_DONT_PARALLELIZE)
# GCC 12 reports false "may be used uninitialized" inside Eigen's AVX-512 kernels.
target_compile_options(fedec_nn PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
