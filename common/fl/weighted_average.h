// WeightedAverager: the FedAvg mean of a cluster's models, streamed one model at a time,
// so that the server holds one accumulator per cluster, not one model per robot.
//
//   G = sum_r w_r * W_r / sum_r w_r,   w_r = the robot's sample count |D_r|.
//
// The accumulator is a double per coordinate (twice the fp32 model size): with weights
// up to 1e6 and thousands of robots the rounding error of a double sum stays ~1e-12
// relative, far below fp32's 6e-8, so no Kahan compensation is needed, and the inner loop
// is one convert + FMA per value (memory bound; see `fedec bench aggregate`).
//
// Optional norm clipping (RELIABILITY.md D6): with clip_delta_l2_norm > 0 each update's
// delta against the reference model, W_r - G_ref, is scaled down to that L2 norm before
// it is added, so no single robot moves the mean by more than w_r / sum w * clip. This
// keeps a copy of the reference (one more fp32 model).
//
// Thread-safety: not thread-safe; one averager per cluster, fed from one thread.
#ifndef FEDEC_COMMON_FL_WEIGHTED_AVERAGE_H_
#define FEDEC_COMMON_FL_WEIGHTED_AVERAGE_H_

#include <cstdint>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::fl {

class WeightedAverager {
 public:
  // `reference` fixes the layout (names, shapes, is_parameter) every added model must
  // have; its values are used only when clipping. clip_delta_l2_norm 0 = no clipping.
  // REQUIRES: reference.CheckWellFormed() is OK.
  explicit WeightedAverager(const tensor::ModelState& reference,
                            double clip_delta_l2_norm = 0);

  // Adds one model with weight `weight` (> 0, finite). INVALID_ARGUMENT, and nothing
  // added, when the layout differs or the weight is bad. Values are assumed validated
  // (update_validation.h); a non-finite value would poison the mean.
  Status Add(const tensor::ModelState& model, double weight);

  // The weighted mean so far, in the reference's layout. FAILED_PRECONDITION if nothing
  // was added.
  StatusOr<tensor::ModelState> Result() const;

  int64_t count() const { return count_; }
  double total_weight() const { return total_weight_; }
  int64_t clipped_count() const { return clipped_count_; }

 private:
  tensor::ModelState layout_;  // Holds the reference values only when clipping.
  double clip_delta_l2_norm_;
  std::vector<std::vector<double>> sums_;  // One per tensor.
  double total_weight_ = 0;
  int64_t count_ = 0;
  int64_t clipped_count_ = 0;
};

// sum += weight * values, elementwise, in double. Exposed for the benchmark.
void AccumulateScaled(const float* values, int64_t n, double weight, double* sum);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_WEIGHTED_AVERAGE_H_
