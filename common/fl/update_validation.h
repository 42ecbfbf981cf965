// Validation of what a robot uploads, before any aggregation rule sees it: one NaN makes
// the mean NaN, one x1000 update or an inflated sample count dominates the weighted mean
// (RELIABILITY.md D6, D7). Every rejection is INVALID_ARGUMENT naming the robot, the
// tensor or coordinate and the offending value, e.g.
//   "update from robot-3: tensor 'head.bias' value 17 is nan"
//   "update from robot-3: delta L2 norm 5123.4 exceeds the bound 100"
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_UPDATE_VALIDATION_H_
#define FEDEC_COMMON_FL_UPDATE_VALIDATION_H_

#include <cstdint>
#include <span>
#include <string_view>

#include "common/base/status.h"
#include "common/tensor/model_state.h"

namespace fedec::fl {

struct UpdateLimits {
  // Bound on ||update - reference||_2 (the robot's step away from the model it was sent);
  // 0 disables the check.
  double max_delta_l2_norm = 0;
  // Bound on ||update||_2 itself; 0 disables the check.
  double max_l2_norm = 0;
  // num_samples must lie in [1, max_num_samples].
  int64_t max_num_samples = 1'000'000;
};

struct EmbeddingLimits {
  int dim = 512;                // Exact length expected.
  double max_l2_norm = 1e4;     // Bound on ||embedding||_2.
};

// OK when num_samples is within the cap and `update` has the layout of `reference` (same
// tensor names in order, same shapes, values filling them), holds only finite values and
// respects the norm bounds: the UpdateValidator (update_validator.h) run over the whole
// model. `reference` is the model the robot trained from (its values are used by the
// delta bound). REQUIRES: `reference` is well formed.
Status ValidateUpdate(std::string_view robot_id, const tensor::ModelState& update,
                      int64_t num_samples, const tensor::ModelState& reference,
                      const UpdateLimits& limits);

// OK when the embedding has limits.dim finite values, is not all zero and its L2 norm is
// at most limits.max_l2_norm.
Status ValidateEmbedding(std::string_view robot_id, std::span<const float> embedding,
                         const EmbeddingLimits& limits);

// ||update - reference||_2 in double. REQUIRES: the same layout.
double DeltaL2Norm(const tensor::ModelState& update, const tensor::ModelState& reference);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_UPDATE_VALIDATION_H_
