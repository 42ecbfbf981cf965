#include "tools/sim/robot.h"

#include <cmath>

namespace fedec::sim {

RobotState StepRobot(const World& world, const RobotSpec& spec, const RobotState& state, float v,
                     float omega) {
  if (state.collided) return state;
  const TerrainSpec& ground = Terrain(world.TerrainAt(state.pose.x, state.pose.y));
  RobotState next = state;
  const float yaw_mid = state.pose.yaw + 0.5f * ground.nu * omega * spec.dt_s;
  next.pose.x += ground.mu * v * std::cos(yaw_mid) * spec.dt_s;
  next.pose.y += ground.mu * v * std::sin(yaw_mid) * spec.dt_s;
  next.pose.yaw += ground.nu * omega * spec.dt_s;
  const int hit = world.TouchedObstacle(next.pose.x, next.pose.y, spec.radius_m, spec.height_m);
  if (hit >= 0) {
    RobotState stopped = state;  // Stops where it touched, facing the obstacle.
    stopped.collided = true;
    stopped.obstacle = hit;
    return stopped;
  }
  return next;
}

}  // namespace fedec::sim
