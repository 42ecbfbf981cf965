// What closes the loop of a navigation trial (`fedec nav`): the world's true traversability
// through the MPC (the MPC oracle), a perfect collision predictor on BADGR's sampling
// planner (the collision oracle), a trained WayFAST model through the MPC, or a trained
// BADGR model through the sampling planner; and the quality figures it gathers over the
// trials it drives (the WayFAST model against the oracle on every frame, the BADGR model's
// scores against the collision oracle's verdicts).
//
// Thread-safety: not thread-safe; one trial at a time (the figures accumulate).
#ifndef FEDEC_TOOLS_NAV_TRIAL_DRIVER_H_
#define FEDEC_TOOLS_NAV_TRIAL_DRIVER_H_

#include <memory>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "tools/sim/world.h"
#include "nlohmann/json.hpp"
#include "robot/nav/badgr_scorer.h"
#include "tools/nav/collision_quality.h"
#include "robot/nav/nav_model.h"
#include "tools/nav/nav_trial.h"
#include "tools/nav/prediction_audit.h"
#include "robot/nav/sampling_planner.h"
#include "robot/nav/wayfast_predictor.h"

namespace fedec::nav {

struct TrialDriverOptions {
  bool oracle = false;           // The world's truth instead of a model.
  bool oracle_sampling = false;  // With oracle: the sampling planner with the collision oracle.
  std::string model_path;        // Without oracle: a weight blob (nav_model.h).
  std::string preset;            // Empty: inferred from the blob's layout.
  // The sampling planner's settings (BADGR and the collision oracle; horizon and step stay
  // BADGR's). With a model, WithLearntScorerRules() is applied on top, then the overrides.
  robot::nav::SamplingOptions sampling;
  int risk_neighbours = -1;  // >= 0: overrides the rules' neighbourhood.
  double memory_p = -1;      // >= 0: overrides the memory's threshold.
  int memory_hits = -1;      // >= 0: overrides the plans needed to block a cell.
  robot::nav::BadgrScorerOptions scorer;
};

class TrialDriver {
 public:
  // Loads the model, if any. Fails on a missing, unreadable or unknown model file.
  static StatusOr<std::unique_ptr<TrialDriver>> Create(const TrialDriverOptions& options,
                                                       const NavTrialOptions& trial_options);

  // "oracle", "collision-oracle" or the model's preset name.
  std::string preset() const;

  // Drives one trial (RunTrial or RunSamplingTrial) and adds to the figures.
  StatusOr<TrialResult> Run(const sim::World& world, const TrialSpec& spec,
                            const NavTrialOptions& options, uint64_t seed);

  // The WayFAST model's errors against the oracle over every frame so far (null without).
  nlohmann::json Audit() const;
  // The BADGR model's p (last step) of every candidate it scored against the collision
  // oracle's verdict on it (null without a BADGR model).
  nlohmann::json InLoopCollisionQuality() const;
  // The planner's p of each sequence it drove against the collision oracle's verdict on it
  // from where it was planned (null without a BADGR model).
  nlohmann::json DrivenCollisionQuality() const;

 private:
  TrialDriver() = default;
  void SetSampling(const TrialDriverOptions& options, const NavTrialOptions& trial_options);
  void JudgeDriven(const sim::World& world, const NavTrialOptions& options,
                   const std::vector<DrivenPlan>& driven);

  bool collision_oracle_ = false;
  std::unique_ptr<robot::nav::NavModel> model_;
  std::unique_ptr<robot::nav::WayfastPredictor> wayfast_;
  std::unique_ptr<robot::nav::BadgrScorer> badgr_;
  robot::nav::SamplingOptions sampling_;
  CollisionQuality in_loop_, driven_;
  PredictionAudit audit_{0, 0};  // Set by Create.
};

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_TRIAL_DRIVER_H_
