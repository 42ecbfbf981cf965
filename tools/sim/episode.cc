#include "tools/sim/episode.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/angles.h"

namespace fedec::sim {
namespace {

Pose2D FreePose(const World& world, const RobotSpec& robot, Rng& rng) {
  const float extent = world.half_size_m() - 4.0f;
  Pose2D pose;
  for (int attempt = 0; attempt < 200; ++attempt) {
    pose.x = static_cast<float>(rng.Uniform(-extent, extent));
    pose.y = static_cast<float>(rng.Uniform(-extent, extent));
    pose.yaw = static_cast<float>(rng.Uniform(-kPi, kPi));
    // Leave room to drive: free within a wider disc than the body.
    if (world.TouchedObstacle(pose.x, pose.y, robot.radius_m + 0.6f, 2.0f) < 0) break;
  }
  return pose;
}

// An obstacle 2-7 m ahead within +-50 degrees, or -1.
int PickTarget(const World& world, const Pose2D& pose, Rng& rng) {
  std::vector<int> candidates;
  const auto& obstacles = world.obstacles();
  for (int i = 0; i < static_cast<int>(obstacles.size()); ++i) {
    const float dx = obstacles[i].x - pose.x, dy = obstacles[i].y - pose.y;
    const float d = std::hypot(dx, dy);
    float bearing = std::atan2(dy, dx) - pose.yaw;
    bearing = std::remainder(bearing, 2 * kPi);
    if (d > 2.0f && d < 7.0f && std::abs(bearing) < 0.87f && obstacles[i].z_min < 0.4f) {
      candidates.push_back(i);
    }
  }
  if (candidates.empty()) return -1;
  return candidates[rng.Int(0, static_cast<int64_t>(candidates.size()) - 1)];
}

}  // namespace

Episode DriveEpisode(const World& world, const RobotSpec& robot, const DriveOptions& options,
                     Rng& rng) {
  Episode e;
  RobotState state;
  state.pose = FreePose(world, robot, rng);
  e.states.push_back(state);
  const int target =
      rng.Bernoulli(options.aim_probability) ? PickTarget(world, state.pose, rng) : -1;
  float omega = static_cast<float>(rng.Uniform(-0.5, 0.5));
  float v = static_cast<float>(rng.Uniform(0.75, 1.25));
  for (int step = 0; step < options.max_steps; ++step) {
    if (target >= 0) {
      const Obstacle& o = world.obstacles()[target];
      float bearing = std::atan2(o.y - state.pose.y, o.x - state.pose.x) - state.pose.yaw;
      bearing = std::remainder(bearing, 2 * kPi);
      omega = 2.0f * bearing + 0.15f * static_cast<float>(rng.Normal());
    } else {
      omega = 0.75f * omega + 0.45f * static_cast<float>(rng.Normal());
    }
    omega = std::clamp(omega, -1.0f, 1.0f);
    v = std::clamp(v + 0.1f * static_cast<float>(rng.Normal()), 0.75f, 1.25f);
    e.commands.push_back({v, omega});
    for (int k = 0; k < robot.substeps(); ++k) {
      state = StepRobot(world, robot, state, v, omega);
      e.states.push_back(state);
    }
    if (state.collided) {
      e.collision_step = step;
      break;
    }
    if (!world.Inside(state.pose.x, state.pose.y, 2.0f)) break;
  }
  return e;
}

}  // namespace fedec::sim
