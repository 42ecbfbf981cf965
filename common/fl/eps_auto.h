// `--eps auto`: DBSCAN's eps chosen from the k-distance curve.
//
// The k-distance of a point, with k = min_pts, is its distance to its k-th nearest point
// counting itself (so to its (k-1)-th nearest other point): the smallest eps that makes
// it a core point. Sorted ascending, the k-distances of clustered data stay low while the
// points are inside clusters and rise where the outliers begin.
//
// Knee rule (documented contract of ChooseEps):
//   1. Sort the k-distances s_0 <= ... <= s_{N-1}; scale the index to [0, 1] and the
//      distance to [0, 1] by (s - s_0) / (s_{N-1} - s_0).
//   2. The knee is the index with the largest distance below the chord from the first to
//      the last point (the "maximum distance to chord" or Kneedle rule on a convex
//      curve); ties go to the lower index.
//   3. A curve without an outlier tail, s_{N-1} <= kFlatTailRatio * s_knee (or with no
//      point below the chord), means every point sits in a cluster: eps = s_{N-1}.
//      Otherwise eps = s_knee.
//   4. eps is multiplied by (1 + kEpsSlack) so that the points that define it stay core
//      points despite rounding.
// Why step 3: a small fleet (9..11 robots in 3 environments, min_pts = 2) often has no
// noise robot, and the knee of a flat curve is a rounding accident that would cut
// clusters apart; taking the largest k-distance keeps every robot core and lets the
// (much larger) gaps between environments separate the clusters.
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_EPS_AUTO_H_
#define FEDEC_COMMON_FL_EPS_AUTO_H_

#include <vector>

#include "common/base/statusor.h"
#include "common/fl/pairwise_distance.h"

namespace fedec::fl {

inline constexpr double kFlatTailRatio = 2.0;
inline constexpr double kEpsSlack = 1e-3;

// The k-distance of every point (unsorted, in point order). For N <= 1024 distances are
// exact (double); above that they come from the GEMM kernel (relative error ~1e-5).
// INVALID_ARGUMENT when k < 1, k > N, or a coordinate is not finite.
StatusOr<std::vector<double>> KDistances(const PointMatrix& points, int k, int threads = 2);

struct EpsChoice {
  double eps = 0;
  std::vector<double> sorted_k_distances;
  int knee_index = 0;       // Index into sorted_k_distances.
  bool flat_tail = false;   // Step 3 applied: eps is the largest k-distance.
};

// eps by the knee rule above. INVALID_ARGUMENT as KDistances, or when every k-distance
// is 0 (all points identical: no eps separates anything).
StatusOr<EpsChoice> ChooseEps(const PointMatrix& points, int min_pts, int threads = 2);

// The knee of an ascending curve by steps 1-2; -1 if no point lies below the chord.
int KneeIndex(const std::vector<double>& sorted);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_EPS_AUTO_H_
