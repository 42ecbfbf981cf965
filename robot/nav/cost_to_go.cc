#include "robot/nav/cost_to_go.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "common/base/check.h"
#include "robot/nav/grid_dijkstra.h"

namespace fedec::robot::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The coarse grid's mean mu per cell, or 0 where any fine cell is blocked: a thin wall
// must not leak through the mean of the cells it crosses.
std::vector<double> CoarseMu(const TraversabilityMap& map, const GridSpec& coarse,
                             double blocked_mu) {
  std::vector<double> sum(static_cast<size_t>(coarse.cols) * coarse.rows, 0.0);
  std::vector<int> count(sum.size(), 0);
  std::vector<bool> blocked(sum.size(), false);
  const GridSpec& fine = map.spec();
  for (int r = 0; r < fine.rows; ++r) {
    for (int c = 0; c < fine.cols; ++c) {
      const Eigen::Vector2d p = map.CellCenter(c, r);
      const int cc = static_cast<int>((p.x() - coarse.origin_x_m) / coarse.resolution_m);
      const int cr = static_cast<int>((p.y() - coarse.origin_y_m) / coarse.resolution_m);
      if (cc < 0 || cr < 0 || cc >= coarse.cols || cr >= coarse.rows) continue;
      const size_t i = static_cast<size_t>(cr) * coarse.cols + cc;
      sum[i] += map.cell(c, r);
      ++count[i];
      if (map.cell(c, r) < blocked_mu) blocked[i] = true;
    }
  }
  for (size_t i = 0; i < sum.size(); ++i) {
    sum[i] = blocked[i] ? 0.0 : count[i] ? sum[i] / count[i] : map.unknown_mu();
  }
  return sum;
}

// The Dijkstra's sources: the goal's cell, and with a goal radius every open cell whose
// centre lies within it.
std::vector<int> GoalCells(const GridSpec& spec, const std::vector<double>& mu,
                           const Eigen::Vector2d& goal_m, int goal_cell,
                           const CostToGoOptions& options) {
  std::vector<int> cells = {goal_cell};
  if (options.goal_radius_m <= 0) return cells;
  const int reach = static_cast<int>(std::ceil(options.goal_radius_m / spec.resolution_m));
  const int gc = goal_cell % spec.cols, gr = goal_cell / spec.cols;
  for (int r = std::max(0, gr - reach); r <= std::min(spec.rows - 1, gr + reach); ++r) {
    for (int c = std::max(0, gc - reach); c <= std::min(spec.cols - 1, gc + reach); ++c) {
      const int i = r * spec.cols + c;
      const Eigen::Vector2d centre(spec.origin_x_m + (c + 0.5) * spec.resolution_m,
                                   spec.origin_y_m + (r + 0.5) * spec.resolution_m);
      if (i == goal_cell || mu[i] < options.blocked_mu) continue;
      if ((centre - goal_m).norm() <= options.goal_radius_m) cells.push_back(i);
    }
  }
  return cells;
}

}  // namespace

CostToGo::CostToGo(const TraversabilityMap& map, const Eigen::Vector2d& goal_m,
                   const CostToGoOptions& options)
    : goal_(goal_m) {
  CHECK_GT(options.resolution_m, 0.0);
  const GridSpec& fine = map.spec();
  spec_ = {fine.origin_x_m, fine.origin_y_m, options.resolution_m,
           static_cast<int>(std::ceil(fine.cols * fine.resolution_m / options.resolution_m)),
           static_cast<int>(std::ceil(fine.rows * fine.resolution_m / options.resolution_m))};
  const std::vector<double> mu = CoarseMu(map, spec_, options.blocked_mu);
  value_.assign(mu.size(), kInf);
  const int gc = std::clamp(static_cast<int>((goal_m.x() - spec_.origin_x_m) / spec_.resolution_m),
                            0, spec_.cols - 1);
  const int gr = std::clamp(static_cast<int>((goal_m.y() - spec_.origin_y_m) / spec_.resolution_m),
                            0, spec_.rows - 1);
  const std::vector<int> sources = GoalCells(spec_, mu, goal_m, gr * spec_.cols + gc, options);
  const auto through = [&](int i, double v, int j, bool diagonal) {
    if (mu[j] < options.blocked_mu) return kInf;
    const double length = spec_.resolution_m * (diagonal ? std::sqrt(2.0) : 1.0);
    const double mean_mu = 0.5 * (mu[i] + mu[j]);  // >= blocked_mu / 2 > 0.
    const double edge = options.metric == GuideMetric::kTravelTime
                            ? length / std::max(mean_mu, 1e-3)
                            : length * (1 + options.traversability_per_m * (1 - mean_mu));
    return v + edge;
  };
  const auto settled = [&](int, double v) {
    max_reachable_ = std::max(max_reachable_, v);
    return false;
  };
  GridDijkstra(spec_.cols, spec_.rows, sources, through, settled, &value_);
}

double CostToGo::CellValue(int col, int row, const Eigen::Vector2d& at) const {
  col = std::clamp(col, 0, spec_.cols - 1);
  row = std::clamp(row, 0, spec_.rows - 1);
  const double v = value_[static_cast<size_t>(row) * spec_.cols + col];
  if (std::isfinite(v)) return v;
  return max_reachable_ + (at - goal_).norm();
}

FieldSample CostToGo::Sample(double x_m, double y_m) const {
  const double gx = (x_m - spec_.origin_x_m) / spec_.resolution_m - 0.5;
  const double gy = (y_m - spec_.origin_y_m) / spec_.resolution_m - 0.5;
  const Eigen::Vector2d at(x_m, y_m);
  if (!(gx > -1 && gy > -1 && gx < spec_.cols && gy < spec_.rows)) {
    const double d = (at - goal_).norm();
    FieldSample s{max_reachable_ + d, Eigen::Vector2d::Zero()};
    if (d > 0) s.gradient = (at - goal_) / d;
    return s;
  }
  const int c0 = static_cast<int>(std::floor(gx)), r0 = static_cast<int>(std::floor(gy));
  const double tx = gx - c0, ty = gy - r0;
  const double v00 = CellValue(c0, r0, at), v10 = CellValue(c0 + 1, r0, at);
  const double v01 = CellValue(c0, r0 + 1, at), v11 = CellValue(c0 + 1, r0 + 1, at);
  FieldSample s;
  s.value = (1 - ty) * ((1 - tx) * v00 + tx * v10) + ty * ((1 - tx) * v01 + tx * v11);
  s.gradient.x() = ((1 - ty) * (v10 - v00) + ty * (v11 - v01)) / spec_.resolution_m;
  s.gradient.y() = ((1 - tx) * (v01 - v00) + tx * (v11 - v10)) / spec_.resolution_m;
  return s;
}

}  // namespace fedec::robot::nav
