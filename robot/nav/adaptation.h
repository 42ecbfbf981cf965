// Adaptation: the paper's scenario in which a robot hits a low branch, the data of that
// run joins its dataset, a round updates its model, and the next run avoids the branch.
//
// The scene: a forest world whose obstacles within `corridor_half_m` of the line from the
// start to the goal are removed, with one low branch (a horizontal bar, sim's kLowBranch,
// at the height of the robot's body) laid across the line halfway, `branch_half_length_m`
// each side of it. So the one thing in the robot's way is the branch.
//
// The scenario: run 1 drives with the model; the run's frames are labelled as the fleet's
// data is (run_samples.h: a collision paints the branch's face mu = 0) and join the
// robot's dataset, repeated `repeat_run` times; `update` changes the model with that
// data (in `fedec nav adapt`, a Fed-EC round of the fleet, cluster_round.h, after which
// the robot holds its cluster's model; LocalUpdate is the robot's local step alone, the
// control); run 2 drives from the same start with the updated model.
//
// Thread-safety: not thread-safe (the model is trained in place).
#ifndef FEDEC_ROBOT_NAV_ADAPTATION_H_
#define FEDEC_ROBOT_NAV_ADAPTATION_H_

#include <cstdint>
#include <functional>

#include "common/base/statusor.h"
#include "common/data/sample.h"
#include "common/models/trainer.h"
#include "common/sim/world.h"
#include "robot/nav/nav_model.h"
#include "robot/nav/nav_trial.h"
#include "robot/nav/run_samples.h"

namespace fedec::robot::nav {

struct BranchScene {
  double corridor_half_m = 3.0;
  double branch_half_length_m = 2.5;
  double branch_height_m = 0.33;  // Axis height; the body is 0.45 m tall.
  double branch_radius_m = 0.07;
};

// Clears the corridor and lays the branch; returns its obstacle index.
int PlaceLowBranch(const sim::Pose2D& start, const Eigen::Vector2d& goal_m,
                   const BranchScene& scene, sim::World* world);

// Updates *model from `with_run` (the robot's data followed by the run's samples); returns
// the loss of its last training epoch.
using ModelUpdate =
    std::function<StatusOr<double>(const data::SampleSource& with_run, NavModel* model)>;

// The update as the robot's own training alone: `train.epochs` epochs on `with_run`.
ModelUpdate LocalUpdate(const models::TrainOptions& train);

struct AdaptationOptions {
  RunSampleOptions run_samples;
  int repeat_run = 4;
  ModelUpdate update;  // Required.
};

struct AdaptationReport {
  TrialResult before, after;
  int branch = -1;
  bool before_hit_branch = false, after_hit_branch = false;
  int run_samples = 0;
  int dataset_samples = 0;
  double train_loss = 0;  // Of the update's last epoch.
};

// REQUIRES: model is a WayFAST model; `world` holds the scene (PlaceLowBranch).
StatusOr<AdaptationReport> RunAdaptation(const sim::World& world, int branch, const TrialSpec& spec,
                                         const NavTrialOptions& options,
                                         const data::SampleSource& dataset,
                                         const AdaptationOptions& adaptation, NavModel* model,
                                         uint64_t seed);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_ADAPTATION_H_
