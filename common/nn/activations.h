// Element-wise activations with their gradients: ReLU and Sigmoid, on tensors of any
// shape. Each layer owns its output and its input gradient; both use the output only,
// so Forward does not need its input to stay alive.
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_NN_ACTIVATIONS_H_
#define FEDEC_COMMON_NN_ACTIVATIONS_H_

#include "common/nn/tensor.h"

namespace fedec::nn {

class ReLU {
 public:
  const Tensor& Forward(const Tensor& x);
  // dx = dy where y > 0, else 0.
  const Tensor& Backward(const Tensor& dy);
  const Tensor& output() const { return y_; }

 private:
  Tensor y_;
  Tensor dx_;
};

class Sigmoid {
 public:
  const Tensor& Forward(const Tensor& x);
  // dx = dy * y * (1 - y).
  const Tensor& Backward(const Tensor& dy);
  const Tensor& output() const { return y_; }

 private:
  Tensor y_;
  Tensor dx_;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_ACTIVATIONS_H_
