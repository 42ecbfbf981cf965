// `--eps silhouette`: DBSCAN's eps chosen as the cut of the robots' linkage tree whose
// clustering has the highest mean silhouette.
//
// Every eps between two consecutive edges of the mutual-reachability tree (eps_gap.h)
// gives the same DBSCAN clustering, so the candidate eps values are the middles (on a log
// scale) of the tree's kSilhouetteCandidates largest jumps, w_{i+1} / w_i. Each candidate
// is scored by the mean silhouette (Rousseeuw 1987) of its clustering over every robot:
//   s(i) = (b(i) - a(i)) / max(a(i), b(i)),
//   a(i) = the mean distance from i to the other members of its cluster,
//   b(i) = the lowest mean distance from i to the members of another cluster,
// and s(i) = 0 for a noise robot (and a cluster of one), which is not a cluster the others
// are compared with. So a cut that makes noise pays for it (a noise robot learns alone),
// and a far outlier does not make every environment look alike: its distance enters no
// b(i).
//
// Rule (documented contract of ChooseEpsBySilhouette):
//   1. Sort the tree edges; take the kSilhouetteCandidates largest ratios w_{i+1} / w_i
//      (w_i > 0) and eps_i = sqrt(w_i * w_{i+1}) for each.
//   2. Cluster with DBSCAN at each eps_i; skip a clustering of fewer than two clusters.
//   3. The best is the highest mean silhouette (ties: the larger eps, fewer clusters).
//      When it is at least kMinSilhouette, eps = its eps_i.
//   4. Otherwise no cut shows structure: eps = w_max * (1 + kEpsSlack), one cluster.
// Why this and not the largest jump alone (eps_gap.h): the largest jump can be the one to
// a single outlier (the gap rule then merges the environments), and on small or noisy
// fleets the jumps between environments are only a little larger than those inside them;
// the silhouette weighs every robot's distance to its own cluster against the next one
// instead of trusting one ratio. kMinSilhouette = 0.5 is
// Kaufman and Rousseeuw's bound for "a reasonable structure" (Finding Groups in Data,
// 1990, ch. 2): below it a split may be an artefact, and one cluster (FedAvg inside the
// fleet) is the safer answer.
//
// Cost: the distance matrix once (shared with the tree), O(N^2 dim), then O(N^2) per
// candidate besides DBSCAN; above kGapRuleMaxPoints points ChooseEpsBySilhouette refuses
// (use the knee rule).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_EPS_SILHOUETTE_H_
#define FEDEC_COMMON_FL_EPS_SILHOUETTE_H_

#include <vector>

#include "common/base/statusor.h"
#include "common/fl/pairwise_distance.h"

namespace fedec::fl {

inline constexpr double kMinSilhouette = 0.5;
inline constexpr int kSilhouetteCandidates = 16;

struct SilhouetteEpsChoice {
  double eps = 0;
  double silhouette = 0;     // The best cut's score (0 when no cut had two clusters).
  bool one_cluster = false;  // Step 4 applied: eps is not the best cut's.
  int candidates = 0;        // Cuts scored in step 2.
};

// The mean silhouette above over every point of `labels` (kNoise points score 0), from the
// row-major n x n distance matrix `d` (ExactDistanceMatrix). INVALID_ARGUMENT when d is
// not labels.size()^2 or the labels hold fewer than two clusters.
StatusOr<double> MeanSilhouette(const std::vector<double>& d, const std::vector<int>& labels);

// eps by the rule above. INVALID_ARGUMENT as MutualReachabilityTreeEdges, for N < 2, or
// when every point coincides.
StatusOr<SilhouetteEpsChoice> ChooseEpsBySilhouette(const PointMatrix& points, int min_pts);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_EPS_SILHOUETTE_H_
