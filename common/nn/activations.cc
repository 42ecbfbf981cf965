#include "common/nn/activations.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::nn {

const Tensor& ReLU::Forward(const Tensor& x) {
  y_.Resize(x.shape());
  const float* __restrict p = x.data();
  float* __restrict q = y_.data();
  const int64_t n = x.size();
  for (int64_t i = 0; i < n; ++i) q[i] = std::max(0.0f, p[i]);
  return y_;
}

const Tensor& ReLU::Backward(const Tensor& dy) {
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  dx_.Resize(dy.shape());
  const float* __restrict y = y_.data();
  const float* __restrict g = dy.data();
  float* __restrict d = dx_.data();
  const int64_t n = dy.size();
  for (int64_t i = 0; i < n; ++i) d[i] = y[i] > 0.0f ? g[i] : 0.0f;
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
  const float* __restrict y = y_.data();
  const float* __restrict g = dy.data();
  float* __restrict d = dx_.data();
  const int64_t n = dy.size();
  for (int64_t i = 0; i < n; ++i) d[i] = g[i] * y[i] * (1.0f - y[i]);
  return dx_;
}

}  // namespace fedec::nn
