#include "robot/nav/run_samples.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/sim/labels.h"
#include "common/sim/renderer.h"
#include "common/sim/rng.h"

namespace fedec::robot::nav {

std::vector<data::Sample> SamplesOfRun(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options, const TrialResult& run,
                                       const RunSampleOptions& sample_options,
                                       uint64_t render_seed) {
  CHECK_GE(sample_options.every_steps, 1);
  // The run's states at every planning step, the start first; the last one carries the
  // collision.
  std::vector<sim::RobotState> states;
  states.push_back({spec.start});
  for (const sim::Pose2D& p : run.path) states.push_back({p});
  if (run.outcome == TrialOutcome::kCollision) {
    states.back().collided = true;
    states.back().obstacle = run.collided_obstacle;
  }
  const int future_steps =
      std::max(1, static_cast<int>(std::lround(sample_options.future_s / options.mpc.dt_s)));
  const sim::Camera camera(options.camera);
  sim::Rng rng(render_seed);
  std::vector<data::Sample> samples;
  for (size_t k = 0; k + 1 < states.size(); k += static_cast<size_t>(sample_options.every_steps)) {
    const sim::Frame f = sim::Render(world, camera, states[k].pose, rng);
    const size_t end = std::min(states.size(), k + 1 + static_cast<size_t>(future_steps));
    const std::span<const sim::RobotState> future(states.data() + k, end - k);
    sim::WayfastLabels labels = sim::PaintWayfastLabels(world, options.robot, f, future);
    data::Sample s;
    s.color = f.color;
    s.depth = f.depth;
    s.path = std::move(labels.path);
    s.mu = std::move(labels.mu);
    s.nu = std::move(labels.nu);
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace fedec::robot::nav
