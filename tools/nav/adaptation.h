// Adaptation: the paper's scenario in which a robot hits a low branch, the data of that
// run joins its dataset, a round updates its model, and the next run avoids the branch.
//
// The scene: a forest world whose obstacles within `corridor_half_m` of the line from the
// start to the goal are removed, with one low branch (a horizontal bar, sim's kLowBranch,
// at the height of the robot's body) laid across the line halfway, `branch_half_length_m`
// each side of it. So the one thing in the robot's way is the branch.
//
// The scenario: run 1 drives with the model. Only a run 1 that hits the branch makes an
// adaptation case; otherwise no update is made (unless `update_without_hit`). The run's
// frames are labelled as the fleet's data is (run_samples.h: a collision paints the
// branch's face mu = 0). Then, for each update condition, from the same starting model:
// the run's samples join the robot's dataset `repeat_run` times (0: not at all, the
// control that tells the run's data from any further training), `update` changes the
// model with that data (in `fedec nav adapt`, a Fed-EC round of the fleet,
// cluster_round.h, after which the robot holds its cluster's model; LocalUpdate is the
// robot's local step alone), and run 2 drives from the same start with the updated model.
// Before any update and after each, the model's mu_hat on the branch's pixels is read
// (obstacle_prediction.h) over run 1's frames (the very frames the update trains on, when
// repeat_run > 0): all the branch pixels the camera returns, and those the run's labels
// reach (path mask, mu = 0); and over held-out views the update never trains on: each of
// run 1's poses shifted `held_out_offset_m` to either side, rendered anew.
//
// Thread-safety: not thread-safe (the model is trained in place).
#ifndef FEDEC_TOOLS_NAV_ADAPTATION_H_
#define FEDEC_TOOLS_NAV_ADAPTATION_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/sample.h"
#include "common/models/trainer.h"
#include "tools/sim/world.h"
#include "robot/nav/nav_model.h"
#include "tools/nav/nav_trial.h"
#include "tools/nav/obstacle_prediction.h"
#include "tools/nav/run_samples.h"

namespace fedec::nav {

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
using ModelUpdate = std::function<StatusOr<double>(const data::SampleSource& with_run,
                                                   robot::nav::NavModel* model)>;

// The update as the robot's own training alone: `train.epochs` epochs on `with_run`.
ModelUpdate LocalUpdate(const models::TrainOptions& train);

struct UpdateCondition {
  std::string name;    // Names it in reports ("round", "round_norun").
  int repeat_run = 4;  // Times the run's samples join the data; 0: not at all.
  ModelUpdate update;  // Required.
};

struct AdaptationOptions {
  RunSampleOptions run_samples;
  std::vector<UpdateCondition> conditions;
  bool update_without_hit = false;  // Run the conditions when run 1 missed the branch too.
  double obstacle_mu = 0.15;        // ObstaclePrediction's threshold.
  double held_out_offset_m = 0.5;   // Sideways shift of the held-out views.
};

// What the model predicts on the branch over run 1's frames.
struct BranchPrediction {
  ObstaclePrediction all{-1, 0};       // Every branch pixel the camera returns.
  ObstaclePrediction labelled{-1, 0};  // Those the run's labels reach (path = 255, mu = 0).
  ObstaclePrediction held_out{-1, 0};  // Every branch pixel of the held-out views.
};

struct ConditionReport {
  std::string name;
  int repeat_run = 0;
  int update_samples = 0;  // The dataset plus repeat_run x the run's samples.
  double train_loss = 0;   // Of the update's last epoch.
  BranchPrediction branch;
  TrialResult after;
  bool after_hit_branch = false;
};

struct AdaptationReport {
  int branch = -1;
  TrialResult before;
  bool before_hit_branch = false;  // The scene is an adaptation case.
  int run_samples = 0;
  int dataset_samples = 0;
  BranchPrediction branch_before;
  std::vector<ConditionReport> conditions;  // Empty when run 1 missed the branch (unless
                                            // update_without_hit).
};

// The model holds the last condition's update afterwards.
// REQUIRES: model is a WayFAST model; `world` holds the scene (PlaceLowBranch); every
// condition has an update.
StatusOr<AdaptationReport> RunAdaptation(const sim::World& world, int branch, const TrialSpec& spec,
                                         const NavTrialOptions& options,
                                         const data::SampleSource& dataset,
                                         const AdaptationOptions& adaptation,
                                         robot::nav::NavModel* model, uint64_t seed);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_ADAPTATION_H_
