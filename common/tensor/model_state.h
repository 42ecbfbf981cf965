// ModelState: a model as the federated-learning layers see it, an ordered list of named
// float32 tensors (parameters and batch-norm running statistics). Codecs, the wire
// protocol, validation and aggregation work on this view only and never look inside a
// network; the nn engine converts its models to and from it.
//
// Values are stored row-major (the last dimension varies fastest), as PyTorch's
// state_dict stores them, so that names, shapes and bytes match the PyTorch peer.
//
// Thread-safety: a value type; concurrent reads are safe.
#ifndef FEDEC_COMMON_TENSOR_MODEL_STATE_H_
#define FEDEC_COMMON_TENSOR_MODEL_STATE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace fedec::tensor {

struct NamedTensor {
  std::string name;            // e.g. "r1.0.weight", as in the PyTorch state_dict.
  std::vector<int64_t> shape;  // Empty for a scalar.
  std::vector<float> values;   // Size == product of shape.
  // False for statistics that are not trained by gradients (BN running mean/var).
  bool is_parameter = true;

  int64_t numel() const { return static_cast<int64_t>(values.size()); }
  friend bool operator==(const NamedTensor&, const NamedTensor&) = default;
};

// The number of elements a shape holds (1 for a scalar); -1 if a dimension is negative
// or the product overflows int64.
int64_t ShapeElements(const std::vector<int64_t>& shape);

// "[64, 3, 7, 7]".
std::string ShapeToString(const std::vector<int64_t>& shape);

class ModelState {
 public:
  std::vector<NamedTensor> tensors;

  int64_t TotalElements() const;
  int64_t ParameterElements() const;  // Only tensors with is_parameter.
  // nullptr if there is no tensor of that name.
  const NamedTensor* Find(const std::string& name) const;

  // OK when every tensor's values match its shape and names are unique.
  Status CheckWellFormed() const;
  // OK when `other` has the same tensor names, in the same order, with the same shapes;
  // otherwise the error names the first difference.
  Status CheckSameLayout(const ModelState& other) const;
  // OK when every value is finite; otherwise the error names the tensor and the index.
  Status CheckFinite() const;
  // The L2 norm over every value (in double).
  double L2Norm() const;

  friend bool operator==(const ModelState&, const ModelState&) = default;
};

}  // namespace fedec::tensor

#endif  // FEDEC_COMMON_TENSOR_MODEL_STATE_H_
