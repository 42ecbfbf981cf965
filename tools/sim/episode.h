// Episode: one drive of the robot through a world, logged as BADGR logs them: a
// command (v, omega) per planning step and the state after every integration step.
//
// DriveEpisode starts the robot at a random free pose and drives until it collides, leaves
// the map, or runs `max_steps`. Commands are sampled the way BADGR collects data: v
// uniform in [0.75, 1.25] m/s, omega a smoothed random walk in [-1, 1] rad/s. With
// probability `aim_probability` the robot instead steers at an obstacle a few metres
// ahead, so that a useful share of the data ends in collisions, as the paper's robots
// were driven into obstacles on purpose.
//
// Thread-safety: pure function of its arguments and the Rng it advances.
#ifndef FEDEC_TOOLS_SIM_EPISODE_H_
#define FEDEC_TOOLS_SIM_EPISODE_H_

#include <array>
#include <vector>

#include "tools/sim/rng.h"
#include "tools/sim/robot.h"

namespace fedec::sim {

struct Episode {
  std::vector<std::array<float, 2>> commands;  // Per planning step: v (m/s), omega (rad/s).
  // states[0] is the start; states[k * substeps] the state at the start of step k; the
  // last state ends the final step.
  std::vector<RobotState> states;
  int collision_step = -1;  // The step during which the robot collided, or -1.

  int steps() const { return static_cast<int>(commands.size()); }
};

struct DriveOptions {
  int max_steps = 48;
  double aim_probability = 0.45;
};

Episode DriveEpisode(const World& world, const RobotSpec& robot, const DriveOptions& options,
                     Rng& rng);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_EPISODE_H_
