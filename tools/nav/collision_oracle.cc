#include "tools/nav/collision_oracle.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::nav {

void CollisionSteps(const sim::World& world, const sim::RobotSpec& robot, double action_dt_s,
                    const robot::nav::State& start, const robot::nav::ControlSequence& controls,
                    std::span<double> collided) {
  CHECK(!controls.empty());
  sim::RobotState s;
  s.pose = {static_cast<float>(start.x_m), static_cast<float>(start.y_m),
            static_cast<float>(start.heading_rad)};
  const int substeps = static_cast<int>(std::lround(action_dt_s / robot.dt_s));
  CHECK_GE(substeps, 1);
  for (size_t t = 0; t < collided.size(); ++t) {
    const robot::nav::Control& u = controls[std::min(t, controls.size() - 1)];
    for (int k = 0; k < substeps && !s.collided; ++k) {
      s = sim::StepRobot(world, robot, s, static_cast<float>(u.v_m_per_s),
                         static_cast<float>(u.omega_rad_per_s));
    }
    collided[t] = s.collided ? 1.0 : 0.0;
  }
}

}  // namespace fedec::nav
