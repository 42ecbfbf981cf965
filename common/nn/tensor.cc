#include "common/nn/tensor.h"

#include <algorithm>

#include "common/base/check.h"

namespace fedec::nn {

std::string ShapeString(const Shape& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

int64_t NumElements(const Shape& shape) {
  int64_t n = 1;
  for (int d : shape) {
    CHECK_GE(d, 0) << "negative dimension in " << ShapeString(shape);
    n *= d;
  }
  return n;
}

Tensor::Tensor(Shape shape) { ResizeZero(shape); }

void Tensor::Resize(const Shape& shape) {
  shape_ = shape;
  size_ = NumElements(shape_);
  if (static_cast<int64_t>(data_.size()) < size_) data_.resize(static_cast<size_t>(size_));
}

void Tensor::ResizeZero(const Shape& shape) {
  Resize(shape);
  SetZero();
}

void Tensor::Reshape(const Shape& shape) {
  CHECK_EQ(NumElements(shape), size_) << "reshape " << ShapeString(shape_) << " to "
                                      << ShapeString(shape);
  shape_ = shape;
}

void Tensor::SetZero() { Fill(0.0f); }

void Tensor::Fill(float value) { std::fill(data_.begin(), data_.begin() + size_, value); }

void Tensor::CopyFrom(const Tensor& other) {
  Resize(other.shape());
  std::copy(other.data(), other.data() + other.size(), data());
}

}  // namespace fedec::nn
