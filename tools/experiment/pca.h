// Pca2d: the projection of points on their first two principal axes (the picture of the
// robots' mean embeddings, the paper's Fig. 7). The points are centred on their mean; the
// axes are the two leading eigenvectors of their covariance (Eigen's self-adjoint
// solver), each signed so that its largest-magnitude coordinate is positive, which makes
// the picture the same on every run and platform.
//
// Thread-safety: a pure function.
#ifndef FEDEC_TOOLS_EXPERIMENT_PCA_H_
#define FEDEC_TOOLS_EXPERIMENT_PCA_H_

#include <array>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::experiment {

struct Projection2d {
  std::vector<std::array<double, 2>> points;  // One per input point, in order.
  std::array<double, 2> explained_variance_ratio{0, 0};
};

// `fit` gives the axes; `points` are projected on them (the joining robots are shown in
// the fleet's axes without moving them). INVALID_ARGUMENT for an empty `fit`, rows of
// different lengths, or a dimension below 2.
StatusOr<Projection2d> Pca2d(const std::vector<std::vector<float>>& fit,
                             const std::vector<std::vector<float>>& points);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_PCA_H_
