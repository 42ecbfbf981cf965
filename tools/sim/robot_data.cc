#include "tools/sim/robot_data.h"

#include <algorithm>

#include "tools/sim/labels.h"

namespace fedec::sim {
namespace {

std::unique_ptr<World> MakeWorld(const RobotDataOptions& options, Rng& rng) {
  Rng world_rng = rng.Fork(1);
  return BuildWorld(options.environment, world_rng);
}

CameraSpec MakeCamera(const RobotDataOptions& options, Rng& rng) {
  Rng camera_rng = rng.Fork(2);
  return VaryCamera(options.camera, camera_rng);
}

}  // namespace

RobotDataGenerator::RobotDataGenerator(const RobotDataOptions& options)
    : options_(options),
      rng_(options.seed),
      world_(MakeWorld(options, rng_)),
      camera_(MakeCamera(options, rng_)) {}

SynthSample RobotDataGenerator::Next() {
  while (episode_.steps() == 0 || next_step_ >= episode_.steps()) {
    episode_ = DriveEpisode(*world_, options_.robot, options_.drive, rng_);
    next_step_ = static_cast<int>(rng_.Int(0, options_.frame_every_steps - 1));
  }
  const int substeps = options_.robot.substeps();
  const int step = next_step_;
  next_step_ += options_.frame_every_steps;

  SynthSample out;
  const size_t first = static_cast<size_t>(step) * substeps;
  const size_t last = std::min(episode_.states.size(),
                               first + static_cast<size_t>(options_.path_steps) * substeps + 1);
  out.future.assign(episode_.states.begin() + static_cast<long>(first),
                    episode_.states.begin() + static_cast<long>(last));
  out.pose = episode_.states[first].pose;
  out.frame = Render(*world_, camera_, out.pose, rng_);
  WayfastLabels wayfast = PaintWayfastLabels(*world_, options_.robot, out.frame, out.future);
  BadgrLabels badgr = MakeBadgrLabels(episode_, step, options_.action_steps);
  data::Sample& s = out.sample;
  s.color = out.frame.color;
  s.depth = out.frame.depth;
  s.path = wayfast.path;
  s.mu = wayfast.mu;
  s.nu = wayfast.nu;
  s.actions = std::move(badgr.actions);
  s.collision = std::move(badgr.collision);
  s.done = std::move(badgr.done);
  return out;
}

}  // namespace fedec::sim
