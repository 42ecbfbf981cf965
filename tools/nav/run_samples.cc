#include "tools/nav/run_samples.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "tools/sim/labels.h"
#include "tools/sim/rng.h"

namespace fedec::nav {

RunFrames RenderRunFrames(const sim::World& world, const TrialSpec& spec,
                          const NavTrialOptions& options, const TrialResult& run,
                          const RunSampleOptions& sample_options, uint64_t render_seed) {
  CHECK_GE(sample_options.every_steps, 1);
  RunFrames out;
  out.states.push_back({spec.start});
  for (const sim::Pose2D& p : run.path) out.states.push_back({p});
  if (run.outcome == TrialOutcome::kCollision) {
    out.states.back().collided = true;
    out.states.back().obstacle = run.collided_obstacle;
  }
  const sim::Camera camera(options.camera);
  sim::Rng rng(render_seed);
  for (size_t k = 0; k + 1 < out.states.size();
       k += static_cast<size_t>(sample_options.every_steps)) {
    out.frames.push_back(sim::Render(world, camera, out.states[k].pose, rng));
    out.frame_state.push_back(k);
  }
  return out;
}

std::vector<data::Sample> LabelRunFrames(const sim::World& world, const NavTrialOptions& options,
                                         const RunFrames& run,
                                         const RunSampleOptions& sample_options) {
  const auto future_steps = static_cast<size_t>(
      std::max(1, static_cast<int>(std::lround(sample_options.future_s / options.mpc.dt_s))));
  std::vector<data::Sample> samples;
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const size_t k = run.frame_state[i];
    const size_t end = std::min(run.states.size(), k + 1 + future_steps);
    const std::span<const sim::RobotState> future(run.states.data() + k, end - k);
    sim::WayfastLabels labels =
        sim::PaintWayfastLabels(world, options.robot, run.frames[i], future);
    data::Sample s;
    s.color = run.frames[i].color;
    s.depth = run.frames[i].depth;
    s.path = std::move(labels.path);
    s.mu = std::move(labels.mu);
    s.nu = std::move(labels.nu);
    samples.push_back(std::move(s));
  }
  return samples;
}

std::vector<data::Sample> SamplesOfRun(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options, const TrialResult& run,
                                       const RunSampleOptions& sample_options,
                                       uint64_t render_seed) {
  return LabelRunFrames(world, options,
                        RenderRunFrames(world, spec, options, run, sample_options, render_seed),
                        sample_options);
}

}  // namespace fedec::nav
