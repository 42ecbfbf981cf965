// CollisionMemory: where the BADGR planner's scorer has said the robot would collide,
// remembered over a trial, and the cost-to-go to the goal around those places. This is
// ours, not BADGR's: BADGR's planner is map-free and scores 2 s of actions against a
// heading-to-goal cost, which stops it in front of any obstacle wider than what 2 s can
// get round (with a perfect collision predictor it reached 2 of 20 goals per world).
//
// The memory is a grid of `cell_m` cells (robot-centre positions) over a square around
// the trial's start and goal, a cell either blocked or not. The planner marks the state
// at the end of the first step of a candidate whose cumulative collision probability
// reaches `memory_p` (sampling_planner.h): the robot's centre cannot be there (the step
// ended past the contact, and a step moves less than the body's radius). The cell the
// robot stands in is unmarked (the robot is evidently there), which also lets a model's
// false alarm be driven through and forgotten. Guide() is a CostToGo (cost_to_go.h,
// Dijkstra at cell_m) over the memory, blocked cells impassable, every other cell at
// mu = 1, so it is the shortest way round everything remembered to the goal (with
// `goal_radius_m`, to the nearest open cell of the goal circle); before anything is
// marked it is the octile distance to it. It is rebuilt only after a cell changed.
//
// Evidence (ours): with a perfect predictor one mark is proof, but a learnt model's false
// alarms (precision 0.1-0.35 at p >= 0.5 in Table III's loop) would fill the memory and
// stand the robot still. Observe() counts, per cell, the plans (frames) in which some
// candidate was predicted to collide there; a cell is blocked once `hits_to_block` plans
// have said so (1: the first mark, as MarkBlocked). Clear() forgets a cell's count too.
//
// Tried and measured worse (docs/navigation.md, "The sampling planner's goal cost"): no
// diagonal moves between two blocked cells, interpolating only between reachable cells,
// and marking the way the guide leads when the robot stands still; together they lost
// most of the parking lot's goals with a perfect scorer.
//
// Thread-safety: not thread-safe; one per planner.
#ifndef FEDEC_ROBOT_NAV_COLLISION_MEMORY_H_
#define FEDEC_ROBOT_NAV_COLLISION_MEMORY_H_

#include <optional>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {

struct CollisionMemoryOptions {
  double cell_m = 0.25;
  double margin_m = 15;      // Around the start and the goal.
  int hits_to_block = 1;     // Plans that must predict a collision in a cell (Observe).
  double goal_radius_m = 0;  // Of Guide(): CostToGoOptions::goal_radius_m.
};

class CollisionMemory {
 public:
  // A square grid covering start and goal with `margin_m` on every side.
  CollisionMemory(const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                  const CollisionMemoryOptions& options);

  // Marks the cell of (x, y) blocked; true if it was not. Points off the grid are ignored.
  bool MarkBlocked(double x_m, double y_m);
  // One plan's evidence: every cell holding one or more of `points_m` gains one hit (once
  // per call, however many points fall in it) and is blocked when it reaches
  // hits_to_block. Returns the number of cells newly blocked. Points off the grid are
  // ignored.
  int Observe(std::span<const Eigen::Vector2d> points_m);
  // Unmarks the cell of (x, y) (where the robot is); true if it was blocked.
  bool Clear(double x_m, double y_m);
  bool blocked(double x_m, double y_m) const;
  int blocked_cells() const { return blocked_cells_; }

  // The cost-to-go over the memory (rebuilt if a cell changed since the last call).
  const CostToGo& Guide();

  const Eigen::Vector2d& goal() const { return goal_; }

 private:
  Eigen::Vector2d goal_;
  TraversabilityMap grid_;  // mu 1 (never marked or cleared) or 0 (blocked).
  CostToGoOptions guide_options_;
  std::optional<CostToGo> guide_;
  int hits_to_block_;
  std::vector<int> hits_;  // Per cell, row-major.
  int blocked_cells_ = 0;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_COLLISION_MEMORY_H_
