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
// Thread-safety: a pure function of its arguments.
#ifndef FEDEC_ROBOT_NAV_RUN_SAMPLES_H_
#define FEDEC_ROBOT_NAV_RUN_SAMPLES_H_

#include <cstdint>
#include <vector>

#include "common/data/sample.h"
#include "common/sim/world.h"
#include "robot/nav/nav_trial.h"

namespace fedec::robot::nav {

struct RunSampleOptions {
  int every_steps = 2;  // One frame per 0.2 s of the run.
  double future_s = 3.0;  // The fleet's label horizon (12 x 0.25 s).
};

// REQUIRES: run.path starts one planning step (options.mpc.dt_s) after spec.start.
std::vector<data::Sample> SamplesOfRun(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options, const TrialResult& run,
                                       const RunSampleOptions& sample_options,
                                       uint64_t render_seed);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_RUN_SAMPLES_H_
