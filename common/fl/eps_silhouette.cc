#include "common/fl/eps_silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "common/fl/eps_gap.h"
#include "fmt/format.h"

namespace fedec::fl {
namespace {

// The tree's largest jumps, at most `limit`, as indices i of w_{i+1} / w_i (w sorted).
std::vector<size_t> LargestJumps(const std::vector<double>& w, int limit) {
  std::vector<size_t> jumps;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (w[i] > 0 && w[i + 1] > w[i]) jumps.push_back(i);
  }
  auto ratio = [&w](size_t i) { return w[i + 1] / w[i]; };
  std::stable_sort(jumps.begin(), jumps.end(),
                   [&](size_t a, size_t b) { return ratio(a) > ratio(b); });
  if (jumps.size() > static_cast<size_t>(limit)) jumps.resize(static_cast<size_t>(limit));
  return jumps;
}

}  // namespace

StatusOr<double> MeanSilhouette(const std::vector<double>& d, const std::vector<int>& labels) {
  const size_t n = labels.size();
  if (n == 0 || d.size() != n * n) {
    return InvalidArgumentError(
        fmt::format("silhouette: {} distances for {} labels, needs {}", d.size(), n, n * n));
  }
  const int clusters = 1 + *std::max_element(labels.begin(), labels.end());
  std::vector<int> sizes(static_cast<size_t>(std::max(clusters, 0)), 0);
  for (int label : labels) {
    if (label != kNoise) ++sizes[label];
  }
  const int occupied =
      static_cast<int>(std::count_if(sizes.begin(), sizes.end(), [](int s) { return s > 0; }));
  if (occupied < 2) {
    return InvalidArgumentError(
        fmt::format("silhouette: the {} labels form {} cluster(s), needs 2", n, occupied));
  }
  double total = 0;
  std::vector<double> sum(sizes.size());
  for (size_t i = 0; i < n; ++i) {
    const int own = labels[i];
    if (own == kNoise || sizes[own] < 2) continue;  // Noise and singletons score 0.
    std::fill(sum.begin(), sum.end(), 0.0);
    for (size_t j = 0; j < n; ++j) {
      if (labels[j] != kNoise) sum[labels[j]] += d[i * n + j];
    }
    const double a = sum[own] / (sizes[own] - 1);
    double b = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < sizes.size(); ++c) {
      if (static_cast<int>(c) != own && sizes[c] > 0) b = std::min(b, sum[c] / sizes[c]);
    }
    const double scale = std::max(a, b);
    total += scale > 0 ? (b - a) / scale : 0.0;
  }
  return total / static_cast<double>(n);
}

StatusOr<SilhouetteEpsChoice> ChooseEpsBySilhouette(const PointMatrix& points, int min_pts) {
  if (points.rows < 2) {
    return InvalidArgumentError(fmt::format("eps silhouette: {} point(s), needs 2", points.rows));
  }
  std::vector<double> d;
  ASSIGN_OR_RETURN(std::vector<double> w, MutualReachabilityTreeEdges(points, min_pts, &d));
  std::sort(w.begin(), w.end());
  if (!(w.back() > 0)) {
    return InvalidArgumentError(
        fmt::format("eps silhouette: all {} points coincide, no eps separates them", points.rows));
  }
  SilhouetteEpsChoice choice;
  bool found = false;
  for (size_t i : LargestJumps(w, kSilhouetteCandidates)) {
    const double eps = std::sqrt(w[i] * w[i + 1]);
    ASSIGN_OR_RETURN(DbscanResult clusters, Dbscan(points, {eps, min_pts, 1}));
    StatusOr<double> score = MeanSilhouette(d, clusters.labels);
    if (!score.ok()) continue;  // Fewer than two clusters: nothing to score.
    ++choice.candidates;
    if (!found || *score > choice.silhouette || (*score == choice.silhouette && eps > choice.eps)) {
      found = true;
      choice.silhouette = *score;
      choice.eps = eps;
    }
  }
  if (!found || choice.silhouette < kMinSilhouette) {
    choice.one_cluster = true;
    choice.eps = w.back() * (1.0 + kEpsSlack);
  }
  return choice;
}

}  // namespace fedec::fl
