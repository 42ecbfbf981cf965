#include "common/fl/dbscan.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "fmt/format.h"

namespace fedec::fl {
namespace {

// Union-find over point indices with path halving and union by lower index, so that a
// root is always the lowest index of its set.
class DisjointSets {
 public:
  explicit DisjointSets(int64_t n) : parent_(static_cast<size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), int64_t{0});
  }
  int64_t Find(int64_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void Union(int64_t a, int64_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent_[a] = b;
  }

 private:
  std::vector<int64_t> parent_;
};

Status CheckOptions(const DbscanOptions& o) {
  if (!(o.eps > 0.0) || !std::isfinite(o.eps)) {
    return InvalidArgumentError(fmt::format("DBSCAN eps {} must be finite and > 0", o.eps));
  }
  if (o.min_pts < 1) {
    return InvalidArgumentError(fmt::format("DBSCAN min_pts {} must be >= 1", o.min_pts));
  }
  if (o.threads < 1 || o.block_rows < 1) {
    return InvalidArgumentError(fmt::format("DBSCAN threads {} and block_rows {} must be >= 1",
                                            o.threads, o.block_rows));
  }
  return OkStatus();
}

// Pass 1: neighbour counts, self included.
std::vector<int64_t> CountNeighbours(const DistanceScanner& scanner, double eps) {
  const int64_t n = scanner.rows();
  std::vector<std::vector<int64_t>> counts(static_cast<size_t>(scanner.threads()),
                                           std::vector<int64_t>(static_cast<size_t>(n), 0));
  scanner.ForEachPairWithin(eps, [&](int thread, int64_t i, int64_t j) {
    ++counts[thread][i];
    ++counts[thread][j];
  });
  std::vector<int64_t> total(static_cast<size_t>(n), 1);
  for (const auto& c : counts) {
    for (int64_t i = 0; i < n; ++i) total[i] += c[i];
  }
  return total;
}

struct Links {
  DisjointSets core_sets;
  std::vector<std::pair<int64_t, int64_t>> border_links;  // (non-core point, core point)
};

// Pass 2: connects core points and lists the core neighbours of non-core points.
Links LinkCorePoints(const DistanceScanner& scanner, double eps,
                     const std::vector<uint8_t>& is_core) {
  const int64_t n = scanner.rows();
  std::vector<DisjointSets> sets(static_cast<size_t>(scanner.threads()), DisjointSets(n));
  std::vector<std::vector<std::pair<int64_t, int64_t>>> borders(
      static_cast<size_t>(scanner.threads()));
  scanner.ForEachPairWithin(eps, [&](int thread, int64_t i, int64_t j) {
    if (is_core[i] && is_core[j]) {
      sets[thread].Union(i, j);
    } else if (is_core[i]) {
      borders[thread].emplace_back(j, i);
    } else if (is_core[j]) {
      borders[thread].emplace_back(i, j);
    }
  });
  Links links{DisjointSets(n), {}};
  for (size_t t = 0; t < sets.size(); ++t) {
    for (int64_t i = 0; i < n; ++i) links.core_sets.Union(i, sets[t].Find(i));
    links.border_links.insert(links.border_links.end(), borders[t].begin(), borders[t].end());
  }
  return links;
}

}  // namespace

Status CheckPoints(const PointMatrix& points) {
  if (points.dim < 1) {
    return InvalidArgumentError(fmt::format("points have dimension {}", points.dim));
  }
  for (int64_t i = 0; i < points.rows; ++i) {
    const float* row = points.Row(i);
    for (int k = 0; k < points.dim; ++k) {
      if (!std::isfinite(row[k])) {
        return InvalidArgumentError(
            fmt::format("point {} coordinate {} is {}", i, k, static_cast<double>(row[k])));
      }
    }
  }
  return OkStatus();
}

StatusOr<DbscanResult> Dbscan(const PointMatrix& points, const DbscanOptions& options) {
  RETURN_IF_ERROR(CheckOptions(options));
  RETURN_IF_ERROR(CheckPoints(points));
  const int64_t n = points.rows;
  DistanceScanner scanner(points, options.threads, options.block_rows);
  std::vector<int64_t> counts = CountNeighbours(scanner, options.eps);

  DbscanResult result;
  result.is_core.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) result.is_core[i] = counts[i] >= options.min_pts;
  Links links = LinkCorePoints(scanner, options.eps, result.is_core);

  // Number clusters by their lowest core index: the root of each set is its lowest index.
  result.labels.assign(static_cast<size_t>(n), kNoise);
  for (int64_t i = 0; i < n; ++i) {
    if (!result.is_core[i]) continue;
    int64_t root = links.core_sets.Find(i);
    if (root == i) result.labels[i] = result.num_clusters++;
    else result.labels[i] = result.labels[root];
  }
  // Border points take the lowest cluster number among their core neighbours.
  std::vector<int> border_label(static_cast<size_t>(n), kNoise);
  for (const auto& [point, core] : links.border_links) {
    int label = result.labels[core];
    int& current = border_label[point];
    if (current == kNoise || label < current) current = label;
  }
  for (int64_t i = 0; i < n; ++i) {
    if (!result.is_core[i]) result.labels[i] = border_label[i];
    if (result.labels[i] == kNoise) ++result.noise_points;
  }
  return result;
}

}  // namespace fedec::fl
