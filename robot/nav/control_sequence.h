// Control sequences: what the planner optimises and samples. A sequence holds one control
// per planner step (held for dt each); its rollout is the state after each step under the
// kinodynamic model. Also the initial guesses every solve starts from: the previous plan
// shifted by one step, straight ahead, and constant-curvature arcs to both sides.
//
// Thread-safety: pure functions.
#ifndef FEDEC_ROBOT_NAV_CONTROL_SEQUENCE_H_
#define FEDEC_ROBOT_NAV_CONTROL_SEQUENCE_H_

#include <vector>

#include "Eigen/Core"
#include "robot/nav/kinodynamics.h"

namespace fedec::robot::nav {

using ControlSequence = std::vector<Control>;

// The controller's box: v in [0, v_max], omega in [-omega_max, omega_max].
struct ControlLimits {
  double v_max_m_per_s = 1.0;
  double omega_max_rad_per_s = 1.0;
};

// states[k] is the state after controls[0..k]; states.size() == controls.size().
std::vector<State> Rollout(const State& start, const ControlSequence& controls,
                           const Traction& traction, double dt_s);

Control Clamp(const Control& u, const ControlLimits& limits);

// Drops the first control and repeats the last one: the warm start for the next step.
ControlSequence ShiftedByOneStep(const ControlSequence& previous);

// Constant sequences of `steps` controls: straight at v_max, and arcs at v_max with
// omega = +-omega_max * f for f in `arc_fractions` (each in (0, 1]), left first.
std::vector<ControlSequence> ArcCandidates(int steps, const ControlLimits& limits,
                                           const std::vector<double>& arc_fractions);

// A pure-pursuit guess: at v_max, omega = gain * (bearing to the goal - heading), clamped,
// recomputed along its own rollout.
ControlSequence TowardGoal(const State& start, const Eigen::Vector2d& goal_m, int steps,
                           const ControlLimits& limits, const Traction& traction, double dt_s,
                           double heading_gain_per_s = 2.0);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_CONTROL_SEQUENCE_H_
