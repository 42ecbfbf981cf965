#include "common/nn/activations.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::nn {

const Tensor& ReLU::Forward(const Tensor& x) {
  y_.Resize(x.shape());
  const float* p = x.data();
  float* q = y_.data();
  for (int64_t i = 0; i < x.size(); ++i) q[i] = std::max(0.0f, p[i]);
  return y_;
}

const Tensor& ReLU::Backward(const Tensor& dy) {
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  dx_.Resize(dy.shape());
  for (int64_t i = 0; i < dy.size(); ++i) dx_[i] = y_[i] > 0.0f ? dy[i] : 0.0f;
  return dx_;
}

const Tensor& Sigmoid::Forward(const Tensor& x) {
  y_.Resize(x.shape());
  for (int64_t i = 0; i < x.size(); ++i) y_[i] = 1.0f / (1.0f + std::exp(-x[i]));
  return y_;
}

const Tensor& Sigmoid::Backward(const Tensor& dy) {
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  dx_.Resize(dy.shape());
  for (int64_t i = 0; i < dy.size(); ++i) dx_[i] = dy[i] * y_[i] * (1.0f - y_[i]);
  return dx_;
}

}  // namespace fedec::nn
