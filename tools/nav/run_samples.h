// RunSamples: the training data a navigation run leaves behind, as the paper's robots add
// each run's data to their datasets. The frames are re-rendered at the run's poses every
// `every_steps` planning steps (rendering is deterministic for a seed) and labelled the way
// the fleet's data is (sim::PaintWayfastLabels over the next `future_s` of the run's own
// path): what the robot drove over gets its terrain's mu and nu; where the run ended in a
// collision, the stopped footprint and the face of the obstacle it hit (up to the body's
// height) get 0, and so does every obstacle within sim::WayfastLabelOptions's reach of the
// path (sim/labels.h). BADGR columns are not written (the run's commands are 0.1 s MPC controls,
// not BADGR's 0.25 s actions).
//
// The rendered frames (RenderRunFrames) are kept apart from their labels (LabelRunFrames)
// so that a model's predictions can be read on exactly the frames the run left
// (obstacle_prediction.h: what a model predicts on the branch's pixels).
//
// Thread-safety: pure functions of their arguments.
#ifndef FEDEC_TOOLS_NAV_RUN_SAMPLES_H_
#define FEDEC_TOOLS_NAV_RUN_SAMPLES_H_

#include <cstdint>
#include <vector>

#include "common/data/sample.h"
#include "tools/sim/renderer.h"
#include "tools/sim/world.h"
#include "tools/nav/nav_trial.h"

namespace fedec::nav {

struct RunSampleOptions {
  int every_steps = 2;    // One frame per 0.2 s of the run.
  double future_s = 3.0;  // The fleet's label horizon (12 x 0.25 s).
};

// A run's frames and the states they were rendered at.
struct RunFrames {
  std::vector<sim::RobotState> states;  // Every planning step, the start first; the last
                                        // one carries the collision, if any.
  std::vector<size_t> frame_state;      // Per frame, its index into `states`.
  std::vector<sim::Frame> frames;
};

// REQUIRES: run.path starts one planning step (options.mpc.dt_s) after spec.start;
// sample_options.every_steps >= 1.
RunFrames RenderRunFrames(const sim::World& world, const TrialSpec& spec,
                          const NavTrialOptions& options, const TrialResult& run,
                          const RunSampleOptions& sample_options, uint64_t render_seed);

// One sample per frame of `run`, labelled over the next sample_options.future_s.
std::vector<data::Sample> LabelRunFrames(const sim::World& world, const NavTrialOptions& options,
                                         const RunFrames& run,
                                         const RunSampleOptions& sample_options);

// LabelRunFrames(RenderRunFrames(...)).
std::vector<data::Sample> SamplesOfRun(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options, const TrialResult& run,
                                       const RunSampleOptions& sample_options,
                                       uint64_t render_seed);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_RUN_SAMPLES_H_
