// Cluster identity across rounds, and the cluster of a robot that joins between rounds.
//
// DBSCAN numbers clusters 0, 1, ... afresh each round, in index order; robots, status
// output and stored models need ids that stay put while the fleet does. MatchClusters
// maps this round's clusters to the previous round's stable ids by member overlap:
//   - overlap(new c, old s) = robots in new cluster c whose previous stable id was s;
//   - greedy maximum overlap: pairs with overlap > 0 are taken in order of decreasing
//     overlap, ties broken by the lower old id, then the lower new label; a pair is
//     matched when neither side is matched yet. (Greedy equals the Hungarian optimum in
//     the cases that matter here — one dominant predecessor per cluster — and is
//     deterministic and explainable.)
//   - unmatched new clusters get fresh ids next_id, next_id + 1, ... in new-label order;
//     ids are never reused, so a retired cluster's id cannot name a different group.
// Noise robots have no id and take no part.
//
// AssignJoin implements the JOIN of a new robot (DESIGN.md §1): the cluster of its
// nearest core point if that point is within eps (what DBSCAN would make it: a border
// point of that cluster), else noise. Ties go to the lowest point index.
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_FL_CLUSTER_IDENTITY_H_
#define FEDEC_COMMON_FL_CLUSTER_IDENTITY_H_

#include <map>
#include <span>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/fl/dbscan.h"

namespace fedec::fl {

struct ClusterIdMapping {
  std::vector<int> stable_id;  // Indexed by this round's DBSCAN label.
  int next_id = 0;             // The first id not yet handed out.
  // Robot -> stable id for the robots of this round (noise robots absent).
  std::map<std::string, int> robot_ids;
};

// `previous` maps robots to their stable id last round (noise robots absent); `robots`
// and `labels` are this round's robots and DBSCAN labels (kNoise or 0..num_clusters-1).
// INVALID_ARGUMENT when sizes differ or a label is out of range.
StatusOr<ClusterIdMapping> MatchClusters(const std::map<std::string, int>& previous,
                                         std::span<const std::string> robots,
                                         std::span<const int> labels, int num_clusters,
                                         int next_id);

// The DBSCAN label a new embedding joins (kNoise if none). `points` and `clustering` are
// the last round's embeddings and result. INVALID_ARGUMENT for a wrong dimension or a
// non-finite value.
StatusOr<int> AssignJoin(std::span<const float> embedding, const PointMatrix& points,
                         const DbscanResult& clustering, double eps);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_CLUSTER_IDENTITY_H_
