// StallRecovery: what the MPC loop does when the MPC has stopped short of the goal (ours,
// after the recovery behaviours of navigation stacks such as ROS move_base).
//
// Why: next to an obstacle the MPC's cheapest plan can be to stand still. At rest the
// heading enters no cost term, so nothing pulls the plan toward a turn on the spot, and a
// turn followed by the way out costs more than standing within the 2.5 s horizon
// (robot/nav/README.md, "The forest MPC oracle's stops, traced").
//
// Stall: the robot has moved less than `stall_m` over the last `window_s` (the loop's
// caller ends the trial at the goal, so a stall is always short of it). Manoeuvre: of
// `directions` headings round the robot, the one whose straight ray is free for at least
// `min_free_m` on the clearance map and reaches the lowest cost-to-go within `probe_m`
// (a point inside the goal circle counts as 0, since the cost-to-go aims at the goal
// point and not at the circle), if that is lower than the cost-to-go where the robot
// stands by `min_gain`; a small charge per radian of turn breaks ties toward the nearer
// heading. The robot turns on the spot toward it (the body is a disc: turning cannot
// touch anything the robot does not touch already), then drives along it at v_max until
// `drive_m` from where it stood, the ground `look_ahead_m` ahead is not clear, or
// `max_recovery_s` has passed, then hands back to the MPC (whose warm start the caller
// should drop). At most `max_recoveries` manoeuvres per trial.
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
  double max_recovery_s = 4.0;
  int directions = 24;
  double probe_m = 1.5;
  double min_free_m = 0.4;
  double drive_m = 1.0;
  double look_ahead_m = 0.2;
  double min_gain = 0.2;           // Cost-to-go units (metre-equivalents).
  double turn_cost_per_rad = 0.1;  // Likewise.
  double heading_tolerance_rad = 0.08;
  double clear_mu = 0.15;
  double clearance_margin_m = 0.05;  // Added to the robot's radius for the clearance map.
};

// The manoeuvre chosen from a stall: the heading to turn to, and what it was chosen by.
struct EscapeHeading {
  double heading_rad = 0;
  double free_m = 0;  // Along the ray, up to probe_m.
  double best_value = 0;  // The lowest cost-to-go on the free part of the ray.
};

// The escape heading from `s`, or nullopt when no ray is free and downhill enough.
std::optional<EscapeHeading> ChooseEscape(const State& s, const Eigen::Vector2d& goal_m,
                                          double reached_m, const TraversabilityMap& clearance,
                                          const CostToGo& guide,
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
  // Starts a manoeuvre from `s` (counted); false when ChooseEscape finds none, and then the
  // stall window starts again (no manoeuvre, none counted).
  bool Start(const State& s, const Eigen::Vector2d& goal_m, double reached_m,
             const TraversabilityMap& clearance, const CostToGo& guide);
  // The manoeuvre's control for the step from `s`, or nullopt once it has ended (the
  // window starts again, the MPC drives).
  std::optional<Control> Next(const State& s, const TraversabilityMap& clearance);

  bool active() const { return active_; }
  int recoveries() const { return recoveries_; }

 private:
  StallRecoveryOptions options_;
  ControlLimits limits_;
  double dt_s_;
  int window_steps_;
  std::deque<Eigen::Vector2d> recent_;  // The last window_steps_ + 1 positions.
  bool active_ = false;
  bool turned_ = false;
  int steps_ = 0;
  double heading_rad_ = 0;
  Eigen::Vector2d from_ = Eigen::Vector2d::Zero();
  int recoveries_ = 0;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_STALL_RECOVERY_H_
