// TravelTimeBound: the least time in which the sim robot could drive from a start to
// within `reached_m` of a goal, knowing the whole world, to tell a trial's timeout as the
// world's (no planner could make it in time) or the planner's.
//
// Dijkstra over an 8-connected grid of `resolution_m` cells covering the start, the goal
// and `margin_m` around both: a cell is free when the robot's body (a disc of its radius,
// its height tall) centred on it touches no obstacle (sim::World::TouchedObstacle); an edge
// between free neighbours a, b of length L takes L / (v_max (mu_a + mu_b) / 2), mu being
// the terrain's traction (the sim robot moves at mu v). Turning and acceleration are free,
// so up to the grid's octile paths (at most 8 % longer than straight ones, and a corner
// cut of half a cell) this is a lower bound of any planner's time.
//
// Thread-safety: a pure function of its arguments.
#ifndef FEDEC_TOOLS_NAV_TRAVEL_TIME_BOUND_H_
#define FEDEC_TOOLS_NAV_TRAVEL_TIME_BOUND_H_

#include "Eigen/Core"
#include "tools/sim/robot.h"
#include "tools/sim/world.h"

namespace fedec::nav {

struct TravelTimeOptions {
  double v_max_m_per_s = 1.0;
  double reached_m = 1.5;
  double resolution_m = 0.1;
  double margin_m = 10.0;
};

// Seconds; +infinity when no free path reaches the goal (or the start cell is not free).
double TravelTimeBound(const sim::World& world, const sim::RobotSpec& robot,
                       const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                       const TravelTimeOptions& options);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_TRAVEL_TIME_BOUND_H_
