#include "robot/nav/control_sequence.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {

std::vector<State> Rollout(const State& start, const ControlSequence& controls,
                           const Traction& traction, double dt_s) {
  std::vector<State> states;
  states.reserve(controls.size());
  State s = start;
  for (const Control& u : controls) {
    s = Step(s, u, traction, dt_s);
    states.push_back(s);
  }
  return states;
}

Control Clamp(const Control& u, const ControlLimits& limits) {
  return {std::clamp(u.v_m_per_s, 0.0, limits.v_max_m_per_s),
          std::clamp(u.omega_rad_per_s, -limits.omega_max_rad_per_s, limits.omega_max_rad_per_s)};
}

ControlSequence ShiftedByOneStep(const ControlSequence& previous) {
  CHECK(!previous.empty());
  ControlSequence shifted(previous.begin() + 1, previous.end());
  shifted.push_back(previous.back());
  return shifted;
}

std::vector<ControlSequence> ArcCandidates(int steps, const ControlLimits& limits,
                                           const std::vector<double>& arc_fractions) {
  CHECK_GT(steps, 0);
  std::vector<ControlSequence> out;
  out.push_back(ControlSequence(steps, Control{limits.v_max_m_per_s, 0.0}));
  for (double f : arc_fractions) {
    CHECK(f > 0 && f <= 1) << "arc fraction " << f;
    for (double side : {1.0, -1.0}) {
      out.push_back(ControlSequence(
          steps, Control{limits.v_max_m_per_s, side * f * limits.omega_max_rad_per_s}));
    }
  }
  return out;
}

ControlSequence TowardGoal(const State& start, const Eigen::Vector2d& goal_m, int steps,
                           const ControlLimits& limits, const Traction& traction, double dt_s,
                           double heading_gain_per_s) {
  ControlSequence out(steps);
  State s = start;
  for (int k = 0; k < steps; ++k) {
    const double bearing = std::atan2(goal_m.y() - s.y_m, goal_m.x() - s.x_m);
    out[k] = Clamp({limits.v_max_m_per_s, heading_gain_per_s * WrapAngle(bearing - s.heading_rad)},
                   limits);
    s = Step(s, out[k], traction, dt_s);
  }
  return out;
}

}  // namespace fedec::robot::nav
