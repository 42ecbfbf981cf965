#include "tools/nav/travel_time_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "common/base/check.h"
#include "tools/sim/terrain.h"
#include "robot/nav/grid_dijkstra.h"

namespace fedec::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Grid {
  double x0 = 0, y0 = 0, res = 0;
  int cols = 0, rows = 0;
  Eigen::Vector2d Centre(int c, int r) const {
    return {x0 + (c + 0.5) * res, y0 + (r + 0.5) * res};
  }
  int Index(const Eigen::Vector2d& p) const {
    const int c = std::clamp(static_cast<int>((p.x() - x0) / res), 0, cols - 1);
    const int r = std::clamp(static_cast<int>((p.y() - y0) / res), 0, rows - 1);
    return r * cols + c;
  }
};

// Per cell: the traction mu, or 0 where the body would touch an obstacle or leave the map.
std::vector<double> FreeMu(const sim::World& world, const sim::RobotSpec& robot, const Grid& g) {
  std::vector<double> mu(static_cast<size_t>(g.cols) * g.rows, 0.0);
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d p = g.Centre(c, r);
      const float x = static_cast<float>(p.x()), y = static_cast<float>(p.y());
      if (!world.Inside(x, y, robot.radius_m) ||
          world.TouchedObstacle(x, y, robot.radius_m, robot.height_m) >= 0) {
        continue;
      }
      mu[static_cast<size_t>(r) * g.cols + c] = sim::Terrain(world.TerrainAt(x, y)).mu;
    }
  }
  return mu;
}

}  // namespace

double TravelTimeBound(const sim::World& world, const sim::RobotSpec& robot,
                       const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                       const TravelTimeOptions& options) {
  CHECK_GT(options.resolution_m, 0.0);
  CHECK_GT(options.v_max_m_per_s, 0.0);
  const Eigen::Vector2d lo = start_m.cwiseMin(goal_m).array() - options.margin_m;
  const Eigen::Vector2d hi = start_m.cwiseMax(goal_m).array() + options.margin_m;
  Grid g{lo.x(), lo.y(), options.resolution_m,
         static_cast<int>(std::ceil((hi.x() - lo.x()) / options.resolution_m)),
         static_cast<int>(std::ceil((hi.y() - lo.y()) / options.resolution_m))};
  const std::vector<double> mu = FreeMu(world, robot, g);
  std::vector<double> time(mu.size(), kInf);
  const int start = g.Index(start_m);
  if (mu[start] <= 0) return kInf;
  const auto through = [&](int i, double t, int j, bool diagonal) {
    if (mu[j] <= 0) return kInf;
    const double length = g.res * (diagonal ? std::sqrt(2.0) : 1.0);
    const double edge = length / (options.v_max_m_per_s * 0.5 * (mu[i] + mu[j]));
    return t + edge;
  };
  double reached_s = kInf;
  const auto settled = [&](int i, double t) {
    if ((g.Centre(i % g.cols, i / g.cols) - goal_m).norm() >= options.reached_m) return false;
    reached_s = t;
    return true;
  };
  robot::nav::GridDijkstra(g.cols, g.rows, std::span<const int>(&start, 1), through, settled,
                           &time);
  return reached_s;
}

}  // namespace fedec::nav
