// StallRecovery: what the MPC loop does when the MPC has stopped short of the goal (ours,
// after the recovery behaviours of navigation stacks such as ROS move_base).
//
// Why: next to an obstacle the MPC's cheapest plan can be to stand still. At rest the
// heading enters no cost term, so nothing pulls the plan toward a turn on the spot, and a
// turn followed by the way out costs more than standing within the 2.5 s horizon
// (docs/navigation.md, "The forest oracle's stops, traced").
//
// Stall: the robot has moved less than `stall_m` over the last `window_s` (the loop's
// caller ends the trial at the goal, so a stall is always short of it).
//
// Manoeuvre: the way to the goal at the map's resolution. The cost-to-go is on a 0.5 m
// grid; among trees it routes through gaps narrower than the robot (a coarse cell is open
// when no obstacle is in it, whatever its neighbours hold), and the robot stops in front of
// one (measured in the forest: round most stops no clear cell within 6 m had a lower
// cost-to-go than the way there costs). So at a stall a Dijkstra runs over the clearance
// map's clear cells (the whole map at 0.1 m) from the goal circle's to the robot's, edges
// costed as the guide's (kWeightedLength), and the robot follows that path: turning on the
// spot while its bearing to the point `pursuit_m` ahead on the path is more than
// `turn_in_place_rad` off, or when the ground `look_ahead_m` ahead is not clear (the body
// is a disc: turning cannot touch anything the robot does not touch already); otherwise
// driving at v_max steering toward it. It hands back to the MPC (whose warm start the
// caller should drop) once it has driven `min_drive_m` and the cost-to-go where it is has
// fallen `min_gain` below that where it stalled (past the trap, by the MPC's own guide), or
// after `drive_m`, at the path's end, or after `max_recovery_s`. At most `max_recoveries`
// manoeuvres per trial.
//
// The clearance map is the raw map (not the MPC's blurred view) min-filtered by the robot's
// radius plus a margin: a cell is clear when its mu is at least `clear_mu` (the MPC's
// obstacle threshold, below every terrain's mu), unknown cells at the map's prior; a point
// off it is not clear.
//
// Thread-safety: not thread-safe; one per trial.
#ifndef FEDEC_ROBOT_NAV_STALL_RECOVERY_H_
#define FEDEC_ROBOT_NAV_STALL_RECOVERY_H_

#include <deque>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "robot/nav/control_sequence.h"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/kinodynamics.h"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {

struct StallRecoveryOptions {
  bool enabled = true;
  double window_s = 3.0;
  double stall_m = 0.2;
  int max_recoveries = 10;
  double max_recovery_s = 10.0;
  double min_drive_m = 1.0;
  double drive_m = 5.0;
  double min_gain = 1.0;  // Cost-to-go units (metre-equivalents).
  double pursuit_m = 0.5;
  double look_ahead_m = 0.2;
  double turn_in_place_rad = 0.35;
  double heading_gain_per_s = 2.0;
  double traversability_per_m = 4.0;  // As CostToGoOptions's.
  double clear_mu = 0.15;
  double clearance_margin_m = 0.05;  // Added to the robot's radius for the clearance map.
  double window_half_m = 2.0;        // Of the clearance map the caller cuts for Next.
};

// The way out of a stall: cell centres of the clearance map from the robot's (excluded) to
// the goal circle.
struct EscapePath {
  std::vector<Eigen::Vector2d> points;
  double value = 0;  // Its cost.
};

// The way from `s` to the goal circle over the clear cells of `clearance`, or nullopt when
// there is none.
std::optional<EscapePath> PlanEscape(const State& s, const Eigen::Vector2d& goal_m,
                                     double reached_m, const TraversabilityMap& clearance,
                                     const StallRecoveryOptions& options);

// Whether the robot's centre may be at `p` (see the header comment).
bool Clear(const TraversabilityMap& clearance, const Eigen::Vector2d& p, double clear_mu);

class StallRecovery {
 public:
  // REQUIRES: dt_s > 0 (the loop's step).
  StallRecovery(const StallRecoveryOptions& options, const ControlLimits& limits, double dt_s);

  // Records the robot's pose after a loop step.
  void Observe(const State& s);
  // A stall, with recoveries left and no manoeuvre under way.
  bool Stalled() const;
  // Starts a manoeuvre from `s` (counted) along PlanEscape's path over `clearance` (which
  // should hold the robot and the goal); false when there is none, and then the stall
  // window starts again (no manoeuvre, none counted).
  bool Start(const State& s, const Eigen::Vector2d& goal_m, double reached_m,
             const TraversabilityMap& clearance);
  // The manoeuvre's control for the step from `s` (`clearance` round the robot at least
  // look_ahead_m, `guide` the MPC's), or nullopt once it has ended (the window starts
  // again, the MPC drives).
  std::optional<Control> Next(const State& s, const TraversabilityMap& clearance,
                              const CostToGo& guide);

  bool active() const { return active_; }
  int recoveries() const { return recoveries_; }

 private:
  StallRecoveryOptions options_;
  ControlLimits limits_;
  double dt_s_;
  int window_steps_;
  std::deque<Eigen::Vector2d> recent_;  // The last window_steps_ + 1 positions.
  bool active_ = false;
  int steps_ = 0;
  std::vector<Eigen::Vector2d> path_;
  size_t next_point_ = 0;  // The first point of path_ not yet passed.
  double driven_m_ = 0;
  Eigen::Vector2d last_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d from_ = Eigen::Vector2d::Zero();  // Where it stalled.
  int recoveries_ = 0;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_STALL_RECOVERY_H_
