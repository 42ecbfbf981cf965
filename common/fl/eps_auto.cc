#include "common/fl/eps_auto.h"

#include <algorithm>
#include <cmath>

#include "common/fl/dbscan.h"
#include "fmt/format.h"

namespace fedec::fl {
namespace {

constexpr int64_t kExactLimit = 1024;

// The k-th smallest of `row` (k counts from 1), `row` reordered.
double KthSmallest(std::vector<double>& row, int k) {
  std::nth_element(row.begin(), row.begin() + (k - 1), row.end());
  return row[k - 1];
}

std::vector<double> ExactKDistances(const PointMatrix& points, int k) {
  const int64_t n = points.rows;
  std::vector<double> out(static_cast<size_t>(n));
  std::vector<double> row(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = 0; j < n; ++j) {
      row[j] = i == j ? 0.0 : ExactSquaredDistance(points.Row(i), points.Row(j), points.dim);
    }
    out[i] = std::sqrt(KthSmallest(row, k));
  }
  return out;
}

std::vector<double> GemmKDistances(const PointMatrix& points, int k, int threads) {
  const int64_t n = points.rows;
  std::vector<double> out(static_cast<size_t>(n));
  DistanceScanner scanner(points, threads, 256);
  std::vector<std::vector<double>> rows(static_cast<size_t>(threads),
                                        std::vector<double>(static_cast<size_t>(n)));
  scanner.ForEachRowBlock([&](int thread, int64_t row_begin, int64_t count, const float* d2) {
    std::vector<double>& row = rows[thread];
    for (int64_t r = 0; r < count; ++r) {
      for (int64_t j = 0; j < n; ++j) row[j] = d2[r * n + j];
      row[row_begin + r] = 0.0;  // The point itself, exactly.
      out[row_begin + r] = std::sqrt(KthSmallest(row, k));
    }
  });
  return out;
}

}  // namespace

StatusOr<std::vector<double>> KDistances(const PointMatrix& points, int k, int threads) {
  if (k < 1 || k > points.rows) {
    return InvalidArgumentError(
        fmt::format("k-distance with k = {} needs 1 <= k <= {} points", k, points.rows));
  }
  RETURN_IF_ERROR(CheckPoints(points));
  if (points.rows <= kExactLimit) return ExactKDistances(points, k);
  return GemmKDistances(points, k, std::max(threads, 1));
}

int KneeIndex(const std::vector<double>& sorted) {
  const size_t n = sorted.size();
  if (n < 3) return -1;
  const double lo = sorted.front();
  const double span = sorted.back() - lo;
  if (!(span > 0)) return -1;
  // The chord runs from (0, 0) to (1, 1) after scaling; a point (x, y) lies below it by
  // (x - y) / sqrt(2), so the knee maximises x - y.
  int best = -1;
  double best_gap = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) / static_cast<double>(n - 1);
    const double y = (sorted[i] - lo) / span;
    if (x - y > best_gap) {
      best_gap = x - y;
      best = static_cast<int>(i);
    }
  }
  return best;
}

StatusOr<EpsChoice> ChooseEps(const PointMatrix& points, int min_pts, int threads) {
  ASSIGN_OR_RETURN(std::vector<double> k_distances, KDistances(points, min_pts, threads));
  EpsChoice choice;
  choice.sorted_k_distances = std::move(k_distances);
  std::vector<double>& s = choice.sorted_k_distances;
  std::sort(s.begin(), s.end());
  if (!(s.back() > 0)) {
    return InvalidArgumentError(fmt::format(
        "eps auto: all {} points coincide with their {} nearest, no eps separates them",
        s.size(), min_pts));
  }
  const int knee = KneeIndex(s);
  choice.flat_tail = knee < 0 || s.back() <= kFlatTailRatio * s[knee];
  choice.knee_index = choice.flat_tail ? static_cast<int>(s.size()) - 1 : knee;
  choice.eps = s[choice.knee_index] * (1.0 + kEpsSlack);
  if (!(choice.eps > 0)) {
    // The knee sits on zero distances (duplicates): fall back to the largest k-distance.
    choice.flat_tail = true;
    choice.knee_index = static_cast<int>(s.size()) - 1;
    choice.eps = s.back() * (1.0 + kEpsSlack);
  }
  return choice;
}

}  // namespace fedec::fl
