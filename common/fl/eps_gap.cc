#include "common/fl/eps_gap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "fmt/format.h"

namespace fedec::fl {
namespace {

// core[i] = the distance to the (min_pts - 1)-th nearest other point (0 for min_pts 1).
std::vector<double> CoreDistances(const std::vector<double>& d, int64_t n, int min_pts) {
  std::vector<double> core(static_cast<size_t>(n), 0.0);
  std::vector<double> row(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    std::copy(d.begin() + i * n, d.begin() + (i + 1) * n, row.begin());
    std::nth_element(row.begin(), row.begin() + (min_pts - 1), row.end());
    core[i] = row[min_pts - 1];  // row holds the point itself at distance 0.
  }
  return core;
}

}  // namespace

StatusOr<std::vector<double>> MutualReachabilityTreeEdges(const PointMatrix& points,
                                                          int min_pts,
                                                          std::vector<double>* distances) {
  const int64_t n = points.rows;
  if (min_pts < 1 || min_pts > n) {
    return InvalidArgumentError(
        fmt::format("eps gap: min_pts = {} needs 1 <= min_pts <= {} points", min_pts, n));
  }
  if (n > kGapRuleMaxPoints) {
    return InvalidArgumentError(fmt::format(
        "eps gap: {} points is more than the rule's {} (use the knee rule)", n, kGapRuleMaxPoints));
  }
  RETURN_IF_ERROR(CheckPoints(points));
  std::vector<double> d = ExactDistanceMatrix(points);
  const std::vector<double> core = CoreDistances(d, n, min_pts);
  // Prim's algorithm on the complete graph of mutual-reachability distances.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(static_cast<size_t>(n), inf);
  std::vector<char> in_tree(static_cast<size_t>(n), 0);
  std::vector<double> edges;
  int64_t next = 0;
  for (int64_t added = 0; added < n; ++added) {
    const int64_t u = next;
    in_tree[u] = 1;
    if (added > 0) edges.push_back(best[u]);
    next = -1;
    for (int64_t v = 0; v < n; ++v) {
      if (in_tree[v]) continue;
      const double mr = std::max({core[u], core[v], d[u * n + v]});
      best[v] = std::min(best[v], mr);
      if (next < 0 || best[v] < best[next]) next = v;
    }
  }
  if (distances != nullptr) *distances = std::move(d);
  return edges;
}

StatusOr<GapEpsChoice> ChooseEpsByGap(const PointMatrix& points, int min_pts) {
  if (points.rows < 2) {
    return InvalidArgumentError(fmt::format("eps gap: {} point(s), needs 2", points.rows));
  }
  ASSIGN_OR_RETURN(std::vector<double> edges, MutualReachabilityTreeEdges(points, min_pts));
  GapEpsChoice choice;
  choice.sorted_edges = std::move(edges);
  std::vector<double>& w = choice.sorted_edges;
  std::sort(w.begin(), w.end());
  if (!(w.back() > 0)) {
    return InvalidArgumentError(
        fmt::format("eps gap: all {} points coincide, no eps separates them", points.rows));
  }
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (!(w[i] > 0)) continue;
    const double ratio = w[i + 1] / w[i];
    if (ratio > choice.gap_ratio) {
      choice.gap_ratio = ratio;
      choice.gap_index = static_cast<int>(i);
    }
  }
  if (choice.gap_index >= 0 && choice.gap_ratio >= kMinGapRatio) {
    const size_t i = static_cast<size_t>(choice.gap_index);
    choice.eps = std::sqrt(w[i] * w[i + 1]);
  } else {
    choice.gap_index = -1;
    choice.eps = w.back() * (1.0 + kEpsSlack);
  }
  return choice;
}

}  // namespace fedec::fl
