// The robot: a skid-steer platform (the paper's Terrasentia) driven by (v, omega)
// commands through the WayFAST kinodynamic model, where the terrain under the robot
// scales what the wheels achieve:
//   x' = mu v cos(psi),  y' = mu v sin(psi),  psi' = nu omega.
// The body is a disc `radius_m` wide and `height_m` tall for collisions: it stops dead
// when it would touch an obstacle (a low branch at 0.3 m stops it; one at 1 m does not).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_SIM_ROBOT_H_
#define FEDEC_TOOLS_SIM_ROBOT_H_

#include "tools/sim/camera.h"
#include "tools/sim/world.h"

namespace fedec::sim {

struct RobotSpec {
  float radius_m = 0.30f;       // Body disc for collisions.
  float height_m = 0.45f;       // Body height for collisions.
  float track_width_m = 0.50f;  // Width of the footprint the labels paint.
  float dt_s = 0.05f;           // Integration step.
  float step_s = 0.25f;         // One planning step (BADGR's action duration).
  int substeps() const { return static_cast<int>(step_s / dt_s + 0.5f); }
};

struct RobotState {
  Pose2D pose;
  bool collided = false;  // The robot has hit `obstacle` and stands still.
  int obstacle = -1;
};

// One integration step of length spec.dt_s under command (v m/s, omega rad/s).
RobotState StepRobot(const World& world, const RobotSpec& spec, const RobotState& state, float v,
                     float omega);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_ROBOT_H_
