#include "common/fl/cluster_identity.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "fmt/format.h"

namespace fedec::fl {

StatusOr<ClusterIdMapping> MatchClusters(const std::map<std::string, int>& previous,
                                         std::span<const std::string> robots,
                                         std::span<const int> labels, int num_clusters,
                                         int next_id) {
  if (robots.size() != labels.size()) {
    return InvalidArgumentError(fmt::format("matching clusters: {} robots but {} labels",
                                            robots.size(), labels.size()));
  }
  // overlap[(new label, old id)] = shared robots.
  std::map<std::pair<int, int>, int> overlap;
  for (size_t i = 0; i < robots.size(); ++i) {
    if (labels[i] < kNoise || labels[i] >= num_clusters) {
      return InvalidArgumentError(fmt::format("matching clusters: robot {} has label {} of {}",
                                              robots[i], labels[i], num_clusters));
    }
    auto old = previous.find(robots[i]);
    if (labels[i] != kNoise && old != previous.end()) ++overlap[{labels[i], old->second}];
  }
  // (-overlap, old id, new label): sorting ascending gives the documented order.
  std::vector<std::tuple<int, int, int>> pairs;
  for (const auto& [key, count] : overlap) pairs.emplace_back(-count, key.second, key.first);
  std::sort(pairs.begin(), pairs.end());

  ClusterIdMapping out;
  out.stable_id.assign(static_cast<size_t>(num_clusters), -1);
  std::set<int> used_old;
  for (const auto& [neg_count, old_id, label] : pairs) {
    if (out.stable_id[label] != -1 || used_old.count(old_id)) continue;
    out.stable_id[label] = old_id;
    used_old.insert(old_id);
  }
  int max_seen = next_id - 1;
  for (const auto& [robot, id] : previous) max_seen = std::max(max_seen, id);
  out.next_id = max_seen + 1;
  for (int& id : out.stable_id) {
    if (id == -1) id = out.next_id++;
  }
  for (size_t i = 0; i < robots.size(); ++i) {
    if (labels[i] != kNoise) out.robot_ids[robots[i]] = out.stable_id[labels[i]];
  }
  return out;
}

StatusOr<int> AssignJoin(std::span<const float> embedding, const PointMatrix& points,
                         const DbscanResult& clustering, double eps) {
  if (embedding.size() != static_cast<size_t>(points.dim)) {
    return InvalidArgumentError(fmt::format("join: embedding of length {}, clusters have {}",
                                            embedding.size(), points.dim));
  }
  for (size_t k = 0; k < embedding.size(); ++k) {
    if (!std::isfinite(embedding[k])) {
      return InvalidArgumentError(fmt::format("join: embedding value {} is {}", k,
                                              static_cast<double>(embedding[k])));
    }
  }
  int label = kNoise;
  double best = eps * eps;
  for (int64_t i = 0; i < points.rows; ++i) {
    if (!clustering.is_core[i]) continue;
    const double d2 = ExactSquaredDistance(embedding.data(), points.Row(i), points.dim);
    if (d2 < best || (d2 == best && label == kNoise)) {
      best = d2;
      label = clustering.labels[i];
    }
  }
  return label;
}

}  // namespace fedec::fl
