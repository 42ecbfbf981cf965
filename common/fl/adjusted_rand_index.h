// The adjusted Rand index between two labellings of the same points, as
// sklearn.metrics.adjusted_rand_score computes it (scikit-learn >= 1.1): from the pair
// confusion matrix (ordered pairs of distinct points)
//   tp = sum_ij n_ij^2 - n,  fp = sum_j b_j^2 - sum n_ij^2,  fn = sum_i a_i^2 - sum n_ij^2,
//   tn = n^2 - tp - fp - fn - n,
// ARI = 2 (tp tn - fn fp) / ((tp + fn)(fn + tn) + (tp + fp)(fp + tn)), and 1.0 when
// fn = fp = 0 (identical partitions, including the empty and the all-one-cluster cases).
// Labels are arbitrary integers; DBSCAN's noise label -1 is one more label, as sklearn
// treats it. 1 = the same partition, ~0 = chance, may be negative.
//
// Thread-safety: a pure function.
#ifndef FEDEC_COMMON_FL_ADJUSTED_RAND_INDEX_H_
#define FEDEC_COMMON_FL_ADJUSTED_RAND_INDEX_H_

#include <span>

#include "common/base/statusor.h"

namespace fedec::fl {

// INVALID_ARGUMENT when the labellings have different lengths.
StatusOr<double> AdjustedRandIndex(std::span<const int> labels_true,
                                   std::span<const int> labels_pred);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_ADJUSTED_RAND_INDEX_H_
