// Tensor: a dense float32 array with a shape, row-major (NCHW for images: the last
// dimension varies fastest), 64-byte aligned so that Eigen's AVX-512 kernels can map it.
//
// Layers own the tensors they produce and reuse them across steps: Resize keeps the
// allocation when the element count does not grow, so a training loop at a fixed batch
// size allocates nothing after its first step.
//
// Thread-safety: a value type; concurrent reads are safe, writes need external locking.
#ifndef FEDEC_COMMON_NN_TENSOR_H_
#define FEDEC_COMMON_NN_TENSOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"

namespace fedec::nn {

using Shape = std::vector<int>;

// "[2, 3, 96, 128]".
std::string ShapeString(const Shape& shape);
int64_t NumElements(const Shape& shape);

class Tensor {
 public:
  Tensor() = default;
  // A zero-filled tensor of `shape`.
  explicit Tensor(Shape shape);

  // Changes the shape; the values are unspecified afterwards (they are kept when the
  // element count is unchanged). Reuses the allocation when it is large enough.
  void Resize(const Shape& shape);
  // Resize then fill with zeros.
  void ResizeZero(const Shape& shape);
  // Changes the shape without touching the values. REQUIRES: same element count.
  void Reshape(const Shape& shape);

  const Shape& shape() const { return shape_; }
  int rank() const { return static_cast<int>(shape_.size()); }
  // REQUIRES: 0 <= i < rank().
  int dim(int i) const { return shape_[static_cast<size_t>(i)]; }
  int64_t size() const { return size_; }

  float* data() { return data_.data(); }
  const float* data() const { return data_.data(); }
  float& operator[](int64_t i) { return data_[static_cast<size_t>(i)]; }
  float operator[](int64_t i) const { return data_[static_cast<size_t>(i)]; }

  void SetZero();
  void Fill(float value);
  // Copies shape and values from `other`, reusing this tensor's allocation.
  void CopyFrom(const Tensor& other);

 private:
  Shape shape_;
  int64_t size_ = 0;
  std::vector<float, Eigen::aligned_allocator<float>> data_;
};

// Row-major and column-major Eigen views of raw float storage.
using MatrixRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixCM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using MapRM = Eigen::Map<MatrixRM, Eigen::Unaligned>;
using ConstMapRM = Eigen::Map<const MatrixRM, Eigen::Unaligned>;
using MapCM = Eigen::Map<MatrixCM, Eigen::Unaligned>;
using ConstMapCM = Eigen::Map<const MatrixCM, Eigen::Unaligned>;

// A tensor of the model: a trainable parameter (with its gradient) or a statistic such
// as a batch-norm running mean (is_parameter false, grad unused). `name` is the
// tensor's name in the PyTorch state_dict ("r2.1.c1.weight").
struct Parameter {
  std::string name;
  Tensor value;
  Tensor grad;
  bool is_parameter = true;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_TENSOR_H_
