// ConvTranspose2d: the transposed (fractionally strided) convolution of PyTorch's
// nn.ConvTranspose2d (groups = dilation = 1, output_padding = 0), the adjoint of Conv2d.
//
//   input  [N, Cin, H, W]
//   output [N, Cout, Ho, Wo], Ho = (H - 1) * S - 2P + K, Wo likewise
//   weight [Cin, Cout, K, K], bias [Cout]
//
// Per batch item: col[H*W, Cout*K*K] = x^T[H*W, Cin] * W, then Col2Im scatters the
// columns into the output (the data movement of Conv2d's input gradient). Backward is
// Im2Col of the output gradient followed by two GEMMs. Threads as in Conv2d.
//
// Forward keeps a pointer to its input (alive and unchanged until Backward).
// Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_NN_CONV_TRANSPOSE2D_H_
#define FEDEC_COMMON_NN_CONV_TRANSPOSE2D_H_

#include <string>
#include <vector>

#include "common/nn/conv2d.h"
#include "common/nn/random.h"
#include "common/nn/tensor.h"

namespace fedec::nn {

class ConvTranspose2d {
 public:
  // Tensors "<name>.weight" and "<name>.bias".
  ConvTranspose2d(const std::string& name, const Conv2dOptions& options);

  // PyTorch's default: uniform in +-1/sqrt(Cout*K*K) (its fan-in of the [Cin, Cout, K, K]
  // weight is dimension 1 times the kernel area).
  void Initialize(Rng* rng);
  void CollectParameters(std::vector<Parameter*>* out);

  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

  Parameter weight;
  Parameter bias;

 private:
  Conv2dOptions options_;
  const Tensor* x_ = nullptr;
  Tensor y_;
  Tensor dx_;
  std::vector<Tensor> col_;  // Per thread.
  std::vector<Tensor> dw_;   // Per thread, [Cout*K*K, Cin] column-major.
  std::vector<Tensor> db_;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_CONV_TRANSPOSE2D_H_
