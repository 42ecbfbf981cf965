#include "common/nn/max_pool2d.h"

#include <algorithm>
#include <limits>

#include "common/base/check.h"
#include "common/nn/parallel.h"

namespace fedec::nn {

MaxPool2d::MaxPool2d(int kernel, int stride, int padding)
    : kernel_(kernel), stride_(stride), padding_(padding) {
  CHECK_GT(kernel, 0);
  CHECK_GT(stride, 0);
  CHECK(padding >= 0 && padding <= kernel / 2) << "padding " << padding;
}

const Tensor& MaxPool2d::Forward(const Tensor& x) {
  CHECK_EQ(x.rank(), 4) << ShapeString(x.shape());
  input_shape_ = x.shape();
  const int h = x.dim(2), w = x.dim(3);
  const int ho = (h + 2 * padding_ - kernel_) / stride_ + 1;
  const int wo = (w + 2 * padding_ - kernel_) / stride_ + 1;
  CHECK(ho > 0 && wo > 0) << "max pool input " << ShapeString(x.shape());
  const int64_t planes = static_cast<int64_t>(x.dim(0)) * x.dim(1);
  y_.Resize({x.dim(0), x.dim(1), ho, wo});
  argmax_.resize(static_cast<size_t>(y_.size()));
  ParallelFor(planes, [&](int64_t begin, int64_t end, int) {
    for (int64_t pl = begin; pl < end; ++pl) {
      const float* in = x.data() + pl * h * w;
      float* out = y_.data() + pl * ho * wo;
      int32_t* arg = argmax_.data() + pl * ho * wo;
      for (int oh = 0; oh < ho; ++oh) {
        const int h0 = std::max(0, oh * stride_ - padding_);
        const int h1 = std::min(h, oh * stride_ - padding_ + kernel_);
        for (int ow = 0; ow < wo; ++ow) {
          const int w0 = std::max(0, ow * stride_ - padding_);
          const int w1 = std::min(w, ow * stride_ - padding_ + kernel_);
          float best = -std::numeric_limits<float>::infinity();
          int32_t best_i = h0 * w + w0;
          for (int ih = h0; ih < h1; ++ih) {
            for (int iw = w0; iw < w1; ++iw) {
              const float v = in[ih * w + iw];
              if (v > best || std::isnan(v)) {
                best = v;
                best_i = ih * w + iw;
                if (std::isnan(v)) break;
              }
            }
          }
          out[oh * wo + ow] = best;
          arg[oh * wo + ow] = best_i;
        }
      }
    }
  });
  return y_;
}

const Tensor& MaxPool2d::Backward(const Tensor& dy) {
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  dx_.ResizeZero(input_shape_);
  const int64_t plane_in = static_cast<int64_t>(input_shape_[2]) * input_shape_[3];
  const int64_t plane_out = static_cast<int64_t>(y_.dim(2)) * y_.dim(3);
  const int64_t planes = static_cast<int64_t>(y_.dim(0)) * y_.dim(1);
  ParallelFor(planes, [&](int64_t begin, int64_t end, int) {
    for (int64_t pl = begin; pl < end; ++pl) {
      float* d = dx_.data() + pl * plane_in;
      const float* g = dy.data() + pl * plane_out;
      const int32_t* arg = argmax_.data() + pl * plane_out;
      for (int64_t j = 0; j < plane_out; ++j) d[arg[j]] += g[j];
    }
  });
  return dx_;
}

}  // namespace fedec::nn
