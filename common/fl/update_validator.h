// UpdateValidator: the rules of fl::ValidateUpdate applied tensor by tensor, for a model
// that arrives (or is decoded) one tensor at a time and is never held whole: each tensor
// must have the layout's name and shape at its position, values that fill the shape, and
// only finite values; the L2 norm of the model and of its step from the base model are
// summed as tensors come and checked against the limits by Finish, which also checks that
// no tensor is missing. ValidateUpdate is this validator run over a whole model, so the
// rules, their order within a tensor and their messages live here once:
//   "update from robot-3: tensor 'head.bias' value 17 is nan"
//   "update from robot-3: delta L2 norm 5123.4 exceeds the bound 100"
// Every rejection is INVALID_ARGUMENT naming the robot; the first one sticks (later calls
// return it again), so a caller may stop feeding at any point.
//
// A tensor comes either as model values (AddTensor) or as a delta on the base model
// (AddDelta: the model's values are base + delta in float, as proto::ApplyDelta computes
// them). The base tensor gives the delta norm; without one the delta norm is not summed.
//
// Thread-safety: one thread at a time per object.
#ifndef FEDEC_COMMON_FL_UPDATE_VALIDATOR_H_
#define FEDEC_COMMON_FL_UPDATE_VALIDATOR_H_

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/fl/update_validation.h"
#include "common/tensor/model_state.h"

namespace fedec::fl {

class UpdateValidator {
 public:
  // `layout`: the names and shapes expected, in order (a well-formed model, e.g. the
  // preset's); it must outlive the validator.
  UpdateValidator(std::string_view robot_id, const tensor::ModelState& layout,
                  const UpdateLimits& limits);

  // Checks the next tensor of the model (position tensors_checked()) and adds it to the
  // norms. `base`: the values of the base model's tensor at that position (the model the
  // robot trained from), or empty when there is none.
  Status AddTensor(const tensor::NamedTensor& tensor, std::span<const float> base);
  // The same for the next tensor of a delta on the base model. REQUIRES: a base tensor.
  // For both, REQUIRES: a base tensor, when given, has the layout's shape (the caller's
  // own model: a mismatch is a bug, not bad input).
  Status AddDelta(const tensor::NamedTensor& delta, std::span<const float> base);
  // After the last tensor: every tensor of the layout came, and the norms are within the
  // limits. Does not look at num_samples (ValidateUpdate does).
  Status Finish();
  // OK when a model of `count` tensors can have the layout; for a caller that knows the
  // count before the tensors (Finish checks it in any case).
  Status CheckTensorCount(size_t count);

  size_t tensors_checked() const { return tensors_; }

 private:
  Status Add(const tensor::NamedTensor& tensor, std::span<const float> base, bool is_delta);
  // The reason `tensor` cannot be the next tensor of the layout, or "".
  std::string LayoutMismatch(const tensor::NamedTensor& tensor) const;
  Status Reject(std::string_view detail);

  const std::string robot_id_;
  const tensor::ModelState& layout_;
  const UpdateLimits limits_;
  Status verdict_;  // The first rejection.
  size_t tensors_ = 0;
  double model_sum_sq_ = 0;
  double delta_sum_sq_ = 0;
};

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_UPDATE_VALIDATOR_H_
