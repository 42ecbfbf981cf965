// Robust aggregation rules for a cluster, as alternatives to the weighted mean when some
// robots may be poisoned (RELIABILITY.md D6):
//   - coordinate-wise median: per coordinate, the median of the R values (the mean of
//     the two middle values for even R, as numpy.median);
//   - coordinate-wise trimmed mean: per coordinate, drop the floor(trim_fraction * R)
//     lowest and highest values and average the rest (scipy.stats.trim_mean).
// Both are unweighted: a sample count is itself a value an attacker chooses.
//
// Memory: unlike WeightedAverager these need every update at once — R models of the
// cluster held by the caller plus one R-float scratch row and the output model, i.e.
// R x model size (a thousand 76.5 MB wayfast updates = 76.5 GB: for small clusters or
// lite models only). Time O(P * R) (nth_element per coordinate).
// Validate updates first (update_validation.h): a NaN would make the order undefined.
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_ROBUST_AGGREGATION_H_
#define FEDEC_COMMON_FL_ROBUST_AGGREGATION_H_

#include <span>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::fl {

// INVALID_ARGUMENT for no models or models whose layouts differ (naming the first
// difference).
StatusOr<tensor::ModelState> CoordinateWiseMedian(
    std::span<const tensor::ModelState* const> models);

// REQUIRES-style check: trim_fraction in [0, 0.5), else INVALID_ARGUMENT.
StatusOr<tensor::ModelState> CoordinateWiseTrimmedMean(
    std::span<const tensor::ModelState* const> models, double trim_fraction);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_ROBUST_AGGREGATION_H_
