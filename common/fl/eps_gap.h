// `--eps gap`: DBSCAN's eps from the largest gap in the robots' linkage distances.
//
// With min_pts = m, DBSCAN's clusters of core points at radius eps are the connected parts
// of the minimum spanning tree of the mutual-reachability distance
//   d_mr(a, b) = max(core(a), core(b), |a - b|),  core(x) = x's k-distance, k = m
// once every tree edge longer than eps is cut (Campello et al. 2013, HDBSCAN*; with m = 2
// d_mr is the plain distance on tree edges and the tree is single linkage's). So every eps
// between two consecutive sorted tree edges w_i < w_{i+1} gives the same clustering, and a
// fleet whose environments are cleanly separated shows it as one large jump in the edges:
// the edges inside environments are short and alike, those between them long.
//
// Rule (documented contract of ChooseEpsByGap):
//   1. Sort the N - 1 tree edges w_0 <= ... <= w_{N-2}.
//   2. The gap is the i with the largest ratio w_{i+1} / w_i (w_i > 0; ties go to the
//      lower i). When that ratio is at least kMinGapRatio, eps = sqrt(w_i * w_{i+1}), the
//      middle of the gap on a log scale, as far from the edges below as from those above.
//   3. Otherwise no jump stands out (one environment, or a continuum): eps = w_{N-2} *
//      (1 + kEpsSlack), one cluster of every robot.
// Unlike the knee rule (eps_auto.h), which puts eps at the tightest neighbours' scale and
// cuts an environment apart when one of its robots sits a little farther out, the gap
// rule only asks that environments be farther apart than a robot from its own kind.
// A single far outlier is not what it is for: when the jump to an outlier is larger than
// the jump between environments, the environments merge (the outlier is still noise).
//
// Cost: O(N^2 dim) exact distances (Prim's algorithm); above kGapRuleMaxPoints points the
// caller should use the knee rule instead (ChooseEpsByGap refuses them).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_EPS_GAP_H_
#define FEDEC_COMMON_FL_EPS_GAP_H_

#include <cstdint>
#include <vector>

#include "common/base/statusor.h"
#include "common/fl/pairwise_distance.h"

namespace fedec::fl {

inline constexpr double kMinGapRatio = 2.0;
inline constexpr int64_t kGapRuleMaxPoints = 1024;

struct GapEpsChoice {
  double eps = 0;
  std::vector<double> sorted_edges;  // The tree's N - 1 edges, ascending.
  int gap_index = -1;                // i of step 2 (-1: step 3 applied).
  double gap_ratio = 0;              // w_{i+1} / w_i at the largest jump (0 if none).
};

// The mutual-reachability minimum spanning tree's edge weights (unsorted, N - 1 of them).
// INVALID_ARGUMENT when min_pts < 1, min_pts > N, N > kGapRuleMaxPoints or a coordinate is
// not finite.
// `distances`, when given, receives the exact distance matrix the tree was built from
// (ExactDistanceMatrix), for callers that need it too.
StatusOr<std::vector<double>> MutualReachabilityTreeEdges(const PointMatrix& points,
                                                          int min_pts,
                                                          std::vector<double>* distances = nullptr);

// eps by the rule above. INVALID_ARGUMENT as MutualReachabilityTreeEdges, for N < 2, or
// when every edge is 0 (all points identical).
StatusOr<GapEpsChoice> ChooseEpsByGap(const PointMatrix& points, int min_pts);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_EPS_GAP_H_
