// CostToGo: the cheapest cost of driving from every point of a traversability map to the
// goal, the global guidance of the MPC. The MPC sees 2.5 s ahead; with a straight-line
// goal distance it stops in front of a wall or a bog whose way round is longer than that,
// which is a minimum of its cost. With the cost-to-go in place of the straight-line
// distance every detour the map knows of is downhill.
//
// Computed by Dijkstra over the 8-connected grid of `resolution_m` cells (a coarser copy of
// the map: each coarse cell takes the mean mu of the fine cells it covers, unknown ones at
// the prior, or 0 if any of them is blocked), from the goal's cell outward; cells with mu
// below `blocked_mu` cannot be entered. An edge between neighbours a, b of length L costs,
// by `metric`:
//   kWeightedLength  L (1 + traversability_per_m (1 - (mu_a + mu_b) / 2)), the default,
//                    which charges slow ground less than the time it takes (undergrowth,
//                    mu 0.22: 4.1 per metre against 4.5 s; leaf litter, mu 0.62: 2.5
//                    against 1.6 s), so it cuts through slow patches;
//   kTravelTime      L / ((mu_a + mu_b) / 2): the time at full speed, in seconds x v_max,
//                    since the robot moves at mu v (kinodynamics.h). It reached fewer
//                    goals in the forest (docs/navigation.md): the map is mostly
//                    unknown, at the prior, when the guide is computed.
// The value is in metre-equivalents (on open ground with mu = 1 it is the octile distance
// to the goal in both). Unreachable cells and points off the grid
// get the largest reachable value plus their straight-line distance to the goal, so the
// field stays finite and keeps pointing at the goal.
//
// Sample() interpolates bilinearly between cell centres and returns the gradient.
//
// Thread-safety: immutable after construction.
#ifndef FEDEC_ROBOT_NAV_COST_TO_GO_H_
#define FEDEC_ROBOT_NAV_COST_TO_GO_H_

#include <vector>

#include "Eigen/Core"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {

enum class GuideMetric { kTravelTime, kWeightedLength };

struct CostToGoOptions {
  double resolution_m = 0.5;
  GuideMetric metric = GuideMetric::kWeightedLength;
  double traversability_per_m = 4.0;  // kWeightedLength: extra cost per metre of mu = 0.
  double blocked_mu = 0.05;
  // > 0: every open cell whose centre lies within this radius of the goal is a source,
  // so that the guide leads into the goal circle when the goal point itself lies behind
  // or inside an obstacle; 0: the goal's cell alone.
  double goal_radius_m = 0;
};

struct FieldSample {
  double value = 0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
};

class CostToGo {
 public:
  CostToGo(const TraversabilityMap& map, const Eigen::Vector2d& goal_m,
           const CostToGoOptions& options);

  FieldSample Sample(double x_m, double y_m) const;
  const Eigen::Vector2d& goal() const { return goal_; }
  const GridSpec& spec() const { return spec_; }

 private:
  double CellValue(int col, int row, const Eigen::Vector2d& at) const;

  GridSpec spec_;
  Eigen::Vector2d goal_;
  std::vector<double> value_;  // +inf where unreachable.
  double max_reachable_ = 0;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_COST_TO_GO_H_
