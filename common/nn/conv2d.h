// Conv2d: 2-D convolution over NCHW float32 tensors, square kernel, stride, zero padding,
// optional bias; PyTorch's nn.Conv2d (groups = dilation = 1).
//
//   input  [N, Cin, H, W]
//   output [N, Cout, Ho, Wo], Ho = (H + 2P - K) / S + 1, Wo likewise
//   weight [Cout, Cin, K, K], bias [Cout]
//
// Each batch item is one GEMM, out^T[Ho*Wo, Cout] = col[Ho*Wo, Cin*K*K] * W^T, with
// col from Im2Col (a 1x1 stride-1 convolution multiplies the input directly); items are
// spread over the threads, each with its own column buffer and weight-gradient
// accumulator, summed in a fixed order.
//
// Forward keeps a pointer to its input: the input must stay alive and unchanged until
// Backward. Backward adds into weight.grad / bias.grad and returns the input gradient
// (empty if set_needs_input_grad(false)).
//
// Thread-safety: not thread-safe; one layer is used by one training loop.
#ifndef FEDEC_COMMON_NN_CONV2D_H_
#define FEDEC_COMMON_NN_CONV2D_H_

#include <string>
#include <vector>

#include "common/nn/random.h"
#include "common/nn/tensor.h"

namespace fedec::nn {

struct Conv2dOptions {
  int in_channels = 1;
  int out_channels = 1;
  int kernel = 1;
  int stride = 1;
  int padding = 0;
  bool bias = true;
};

class Conv2d {
 public:
  // `name` is the module's state_dict prefix ("r1.0"): tensors "<name>.weight", ".bias".
  Conv2d(const std::string& name, const Conv2dOptions& options);

  // PyTorch's default: weight and bias uniform in +-1/sqrt(Cin*K*K).
  void Initialize(Rng* rng);
  // Appends weight (and bias) in state_dict order.
  void CollectParameters(std::vector<Parameter*>* out);
  void set_needs_input_grad(bool needs) { needs_input_grad_ = needs; }

  // REQUIRES: x is [N, Cin, H, W] with H + 2P >= K and W + 2P >= K.
  const Tensor& Forward(const Tensor& x);
  // REQUIRES: dy has the shape of the last Forward's output.
  const Tensor& Backward(const Tensor& dy);

  const Conv2dOptions& options() const { return options_; }
  Parameter weight;
  Parameter bias;  // Empty when options.bias is false.

 private:
  bool Direct() const;  // 1x1, stride 1, no padding: the input is its own column matrix.

  Conv2dOptions options_;
  bool needs_input_grad_ = true;
  const Tensor* x_ = nullptr;
  Tensor y_;
  Tensor dx_;
  std::vector<Tensor> col_;   // Per thread.
  std::vector<Tensor> dcol_;  // Per thread.
  std::vector<Tensor> dw_;    // Per thread: [Cin*K*K, Cout] column-major accumulators.
  std::vector<Tensor> db_;    // Per thread.
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_CONV2D_H_
