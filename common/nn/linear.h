// Linear: y = x W^T + b, PyTorch's nn.Linear, on [N, in] (or any [N, ...] whose trailing
// dimensions multiply to `in`; the output is [N, out]).
//
//   weight [out, in], bias [out]
//
// The GEMMs are split over the threads by output features (forward and weight
// gradient) and by input features (input gradient), so each value is computed by one
// thread in a fixed order.
//
// Forward keeps a pointer to its input (alive and unchanged until Backward); the input
// gradient has the input's shape. Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_NN_LINEAR_H_
#define FEDEC_COMMON_NN_LINEAR_H_

#include <string>
#include <vector>

#include "common/nn/random.h"
#include "common/nn/tensor.h"

namespace fedec::nn {

class Linear {
 public:
  // Tensors "<name>.weight" and "<name>.bias".
  Linear(const std::string& name, int in_features, int out_features, bool bias = true);

  // PyTorch's default: uniform in +-1/sqrt(in).
  void Initialize(Rng* rng);
  void CollectParameters(std::vector<Parameter*>* out);
  void set_needs_input_grad(bool needs) { needs_input_grad_ = needs; }

  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

  Parameter weight;
  Parameter bias;

 private:
  int in_, out_;
  bool has_bias_;
  bool needs_input_grad_ = true;
  const Tensor* x_ = nullptr;
  Tensor y_;
  Tensor dx_;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_LINEAR_H_
