#include "tools/nav/trial_driver.h"

#include <span>
#include <utility>

#include "tools/nav/collision_oracle.h"
#include "tools/nav/oracle_traversability.h"
#include "tools/nav/sim_camera_frame.h"

namespace fedec::nav {

StatusOr<std::unique_ptr<TrialDriver>> TrialDriver::Create(const TrialDriverOptions& options,
                                                           const NavTrialOptions& trial_options) {
  auto d = std::unique_ptr<TrialDriver>(new TrialDriver());
  // What the trial's ground projection uses (nav_trial.cc).
  d->audit_ =
      PredictionAudit(trial_options.camera.max_range_m, trial_options.robot.height_m + 0.05);
  if (options.oracle && !options.oracle_sampling) return d;
  if (options.oracle_sampling) {
    d->collision_oracle_ = true;
    d->SetSampling(options, trial_options);
    return d;
  }
  ASSIGN_OR_RETURN(robot::nav::NavModel model,
                   robot::nav::LoadNavModel(options.model_path, options.preset));
  d->model_ = std::make_unique<robot::nav::NavModel>(std::move(model));
  if (d->model_->preset.kind == models::ModelKind::kWayfast) {
    d->wayfast_ = std::make_unique<robot::nav::WayfastPredictor>(d->model_.get());
  } else {
    d->SetSampling(options, trial_options);
    d->badgr_ = std::make_unique<robot::nav::BadgrScorer>(d->model_.get(), d->sampling_.dt_s,
                                                          options.scorer);
  }
  return d;
}

std::string TrialDriver::preset() const {
  return model_ ? model_->preset.name : collision_oracle_ ? "collision-oracle" : "oracle";
}

StatusOr<TrialResult> TrialDriver::Run(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options, uint64_t seed) {
  const size_t h = static_cast<size_t>(sampling_.horizon_steps);
  if (collision_oracle_) {
    sampling_.seed = seed;
    const FrameCollisionScorer score = [&](const sim::Frame&, const robot::nav::State& start,
                                           std::span<const robot::nav::ControlSequence> c,
                                           std::span<double> p) {
      for (size_t i = 0; i < c.size(); ++i) {
        CollisionSteps(world, options.robot, sampling_.dt_s, start, c[i], p.subspan(i * h, h));
      }
      return OkStatus();
    };
    return RunSamplingTrial(world, spec, options, sampling_, score, seed);
  }
  if (badgr_) {
    sampling_.seed = seed;
    // The model's scores, and what the collision oracle says of the same candidates.
    const FrameCollisionScorer score = [&](const sim::Frame& f, const robot::nav::State& start,
                                           std::span<const robot::nav::ControlSequence> c,
                                           std::span<double> p) {
      RETURN_IF_ERROR(badgr_->Score(ToCameraFrame(f), c, p));
      std::vector<double> truth(h);
      for (size_t i = 0; i < c.size(); ++i) {
        CollisionSteps(world, options.robot, sampling_.dt_s, start, c[i], truth);
        in_loop_.Add(p[i * h + h - 1], truth.back() > 0.5);
      }
      return OkStatus();
    };
    StatusOr<TrialResult> r = RunSamplingTrial(world, spec, options, sampling_, score, seed);
    if (r.ok()) JudgeDriven(world, options, r->driven);
    return r;
  }
  const TraversabilityPredictor predict = [&](const sim::Frame& f) {
    std::vector<float> oracle = OracleTraversability(world, f);
    if (!wayfast_) return StatusOr<std::vector<float>>(std::move(oracle));
    StatusOr<std::vector<float>> mu = wayfast_->Predict(ToCameraFrame(f));
    if (mu.ok()) audit_.Add(f, *mu, oracle);
    return mu;
  };
  return RunTrial(world, spec, options, predict, seed);
}

nlohmann::json TrialDriver::Audit() const {
  if (!wayfast_) return nullptr;
  return {{"ground_pixels", audit_.ground_pixels()},
          {"ground_mean_abs_error", audit_.ground_mean_abs_error()},
          {"ground_mean_signed_error", audit_.ground_mean_signed_error()},
          {"obstacle_pixels", audit_.obstacle_pixels()},
          {"obstacle_mean_prediction", audit_.obstacle_mean_prediction()},
          {"obstacle_share_below_obstacle_mu", audit_.obstacle_share_below_obstacle_mu()}};
}

nlohmann::json TrialDriver::InLoopCollisionQuality() const {
  return badgr_ ? in_loop_.ToJson() : nlohmann::json(nullptr);
}

nlohmann::json TrialDriver::DrivenCollisionQuality() const {
  return badgr_ ? driven_.ToJson() : nlohmann::json(nullptr);
}

void TrialDriver::JudgeDriven(const sim::World& world, const NavTrialOptions& options,
                              const std::vector<DrivenPlan>& driven) {
  std::vector<double> truth(static_cast<size_t>(sampling_.horizon_steps));
  for (const DrivenPlan& d : driven) {
    CollisionSteps(world, options.robot, sampling_.dt_s, d.start, d.controls, truth);
    driven_.Add(d.p_collision, truth.back() > 0.5);
  }
}

void TrialDriver::SetSampling(const TrialDriverOptions& options,
                              const NavTrialOptions& trial_options) {
  sampling_ = options.sampling;
  sampling_.limits = trial_options.mpc.limits;
  // The memory's guide leads into the goal circle, as the MPC's (nav_trial.h).
  sampling_.memory.goal_radius_m = trial_options.cost_to_go.goal_radius_m;
  if (!collision_oracle_) sampling_ = robot::nav::WithLearntScorerRules(sampling_);
  if (options.risk_neighbours >= 0) sampling_.risk_neighbours = options.risk_neighbours;
  if (options.memory_p >= 0) sampling_.memory_p = options.memory_p;
  if (options.memory_hits >= 0) sampling_.memory.hits_to_block = options.memory_hits;
}

}  // namespace fedec::nav
