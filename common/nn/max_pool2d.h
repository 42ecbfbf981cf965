// MaxPool2d: max over square windows of each plane of an NCHW tensor, PyTorch's
// nn.MaxPool2d (dilation 1, floor mode; padding counts as -infinity).
//
//   output [N, C, Ho, Wo], Ho = (H + 2P - K) / S + 1
//
// Forward records the flat index of each window's maximum (the first one on ties, as
// PyTorch does); Backward routes each output gradient to it.
// Thread-safety: not thread-safe. Planes are spread over the threads.
#ifndef FEDEC_COMMON_NN_MAX_POOL2D_H_
#define FEDEC_COMMON_NN_MAX_POOL2D_H_

#include <cstdint>
#include <vector>

#include "common/nn/tensor.h"

namespace fedec::nn {

class MaxPool2d {
 public:
  // REQUIRES: kernel > 0, stride > 0, 0 <= padding <= kernel / 2.
  MaxPool2d(int kernel, int stride, int padding);

  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

 private:
  int kernel_, stride_, padding_;
  Shape input_shape_;
  Tensor y_;
  Tensor dx_;
  std::vector<int32_t> argmax_;  // Index within the input plane, per output element.
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_MAX_POOL2D_H_
