// DBSCAN (Ester et al. 1996) on mean embeddings, with scikit-learn's exact semantics so
// that fedec and `sklearn.cluster.DBSCAN(eps, min_samples, metric="euclidean")` return
// the same labels on the same points:
//   - x_j is a neighbour of x_i when ||x_i - x_j|| <= eps (euclidean, inclusive);
//   - x_i is a core point when it has at least min_pts neighbours, itself included;
//   - clusters are the connected components of core points under the neighbour
//     relation, numbered 0, 1, ... in the order of their lowest-index core point;
//   - a non-core point with a core neighbour (a border point) joins the cluster with the
//     lowest number among its core neighbours' clusters (the first cluster whose
//     expansion reaches it, as sklearn's index-order expansion does);
//   - every other point is noise, label -1.
//
// Algorithm: two blocked passes over the point pairs (pairwise_distance.h), each visiting
// an unordered pair once: pass 1 counts neighbours; pass 2 unions core-core pairs
// (union-find per thread, merged) and records the core neighbours of non-core points (at
// most min_pts - 1 each). Time O(N^2 D / threads) in GEMM; memory O(N * (D + block +
// min_pts)), independent of how dense the neighbourhoods are.
//
// Thread-safety: Dbscan is a pure function; it runs options.threads threads internally.
#ifndef FEDEC_COMMON_FL_DBSCAN_H_
#define FEDEC_COMMON_FL_DBSCAN_H_

#include <cstdint>
#include <vector>

#include "common/base/statusor.h"
#include "common/fl/pairwise_distance.h"

namespace fedec::fl {

inline constexpr int kNoise = -1;

struct DbscanOptions {
  double eps = 0.5;  // Neighbourhood radius, > 0 and finite.
  int min_pts = 2;   // Neighbours (self included) that make a core point, >= 1.
  int threads = 2;
  int block_rows = 512;  // Rows per GEMM block.
};

struct DbscanResult {
  std::vector<int> labels;      // Per point: cluster 0 .. num_clusters-1, or kNoise.
  std::vector<uint8_t> is_core; // Per point: 1 for core points.
  int num_clusters = 0;
  int64_t noise_points = 0;
};

// Clusters the rows of `points`. INVALID_ARGUMENT for bad options, an empty dimension or
// a non-finite coordinate (the error names the row and column).
StatusOr<DbscanResult> Dbscan(const PointMatrix& points, const DbscanOptions& options);

// OK when every coordinate is finite and dim >= 1; otherwise names the row and column.
Status CheckPoints(const PointMatrix& points);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_DBSCAN_H_
