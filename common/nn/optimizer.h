// Optimizers over a model's parameters (tensors with is_parameter; statistics such as
// batch-norm running means are skipped), with PyTorch's update rules:
//
// Adam (torch.optim.Adam, amsgrad off; weight decay is L2 added to the gradient):
//   g += wd * p;  m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)
// SGD (torch.optim.SGD, dampening 0, no Nesterov):
//   g += wd * p;  buf = momentum * buf + g (buf = g at the first step);  p -= lr * buf
//
// Step() reads each parameter's grad; it does not zero it (ZeroGrad does).
// Thread-safety: not thread-safe. The parameters must outlive the optimizer.
#ifndef FEDEC_COMMON_NN_OPTIMIZER_H_
#define FEDEC_COMMON_NN_OPTIMIZER_H_

#include <cstdint>
#include <vector>

#include "common/nn/tensor.h"

namespace fedec::nn {

// Sets every parameter's gradient to zero.
void ZeroGrad(const std::vector<Parameter*>& params);

struct AdamOptions {
  float lr = 1e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 0.0f;
};

class Adam {
 public:
  Adam(std::vector<Parameter*> params, const AdamOptions& options);
  void Step();
  int64_t steps() const { return steps_; }
  void set_lr(float lr) { options_.lr = lr; }

 private:
  std::vector<Parameter*> params_;
  AdamOptions options_;
  std::vector<Tensor> m_, v_;
  int64_t steps_ = 0;
};

struct SgdOptions {
  float lr = 1e-2f;
  float momentum = 0.0f;
  float weight_decay = 0.0f;
};

class Sgd {
 public:
  Sgd(std::vector<Parameter*> params, const SgdOptions& options);
  void Step();

 private:
  std::vector<Parameter*> params_;
  SgdOptions options_;
  std::vector<Tensor> buf_;
  bool first_ = true;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_OPTIMIZER_H_
