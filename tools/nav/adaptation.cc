#include "tools/nav/adaptation.h"

#include <cmath>
#include <numbers>

#include "common/base/check.h"
#include "tools/sim/rng.h"
#include "fmt/format.h"
#include "robot/nav/wayfast_predictor.h"
#include "tools/nav/sim_camera_frame.h"

namespace fedec::nav {
namespace {

// The robot's dataset followed by the run's samples `repeat` times.
class WithRun : public data::SampleSource {
 public:
  WithRun(const data::SampleSource& dataset, const std::vector<data::Sample>& run, int repeat)
      : dataset_(dataset), run_(run), repeat_(repeat) {}
  size_t size() const override { return dataset_.size() + run_.size() * repeat_; }
  StatusOr<data::Sample> Get(size_t i) const override {
    if (i < dataset_.size()) return dataset_.Get(i);
    return run_[(i - dataset_.size()) % run_.size()];
  }

 private:
  const data::SampleSource& dataset_;
  const std::vector<data::Sample>& run_;
  size_t repeat_;
};

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double u = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (a + u * ab - p).norm();
}

// Views of the run the update never trains on: every frame's pose shifted offset_m to
// the left and to the right of its heading.
std::vector<sim::Frame> HeldOutViews(const sim::World& world, const NavTrialOptions& options,
                                     const RunFrames& run, double offset_m, uint64_t seed) {
  const sim::Camera camera(options.camera);
  sim::Rng rng(seed);
  std::vector<sim::Frame> views;
  for (size_t k : run.frame_state) {
    const sim::Pose2D& p = run.states[k].pose;
    for (double side : {-1.0, 1.0}) {
      const auto d = static_cast<float>(side * offset_m);
      const sim::Pose2D shifted{p.x - d * std::sin(p.yaw), p.y + d * std::cos(p.yaw), p.yaw};
      views.push_back(sim::Render(world, camera, shifted, rng));
    }
  }
  return views;
}

// The model's predictions on the branch over the run's frames and the held-out views.
StatusOr<BranchPrediction> PredictBranch(const RunFrames& run,
                                         const std::vector<data::Sample>& samples,
                                         const std::vector<sim::Frame>& held_out, int branch,
                                         const NavTrialOptions& options, double obstacle_mu,
                                         robot::nav::NavModel* model) {
  CHECK_EQ(run.frames.size(), samples.size());
  const ObstaclePrediction empty(branch, options.camera.max_range_m, obstacle_mu);
  BranchPrediction out{empty, empty, empty};
  robot::nav::WayfastPredictor predictor(model);
  for (size_t i = 0; i < run.frames.size() + held_out.size(); ++i) {
    const bool own = i < run.frames.size();
    const sim::Frame& f = own ? run.frames[i] : held_out[i - run.frames.size()];
    StatusOr<std::vector<float>> mu_hat = predictor.Predict(ToCameraFrame(f));
    if (!mu_hat.ok()) return mu_hat.status().WithContext(fmt::format("predicting view {}", i));
    if (!own) {
      out.held_out.Add(f, *mu_hat);
      continue;
    }
    out.all.Add(f, *mu_hat);
    out.labelled.Add(f, *mu_hat, samples[i].path);
  }
  return out;
}

// One run with the model; *hit: it ended on the branch.
Status Drive(const sim::World& world, const TrialSpec& spec, const NavTrialOptions& options,
             int branch, uint64_t seed, robot::nav::NavModel* model, TrialResult* out, bool* hit) {
  robot::nav::WayfastPredictor predictor(model);
  const TraversabilityPredictor predict = [&](const sim::Frame& f) {
    return predictor.Predict(ToCameraFrame(f));
  };
  ASSIGN_OR_RETURN(*out, RunTrial(world, spec, options, predict, seed));
  *hit = out->outcome == TrialOutcome::kCollision && out->collided_obstacle == branch;
  return OkStatus();
}

}  // namespace

ModelUpdate LocalUpdate(const models::TrainOptions& train) {
  return
      [train](const data::SampleSource& with_run, robot::nav::NavModel* model) -> StatusOr<double> {
        models::Trainer trainer(model->model.get(), model->preset, train);
        ASSIGN_OR_RETURN(models::TrainReport report, trainer.Train(with_run));
        return report.epochs.empty() ? 0.0 : report.epochs.back().train_loss;
      };
}

int PlaceLowBranch(const sim::Pose2D& start, const Eigen::Vector2d& goal_m,
                   const BranchScene& scene, sim::World* world) {
  const Eigen::Vector2d a(start.x, start.y);
  std::vector<sim::Obstacle>& obstacles = world->obstacles();
  std::erase_if(obstacles, [&](const sim::Obstacle& o) {
    return DistanceToSegment({o.x, o.y}, a, goal_m) < scene.corridor_half_m + o.BoundRadius();
  });
  const Eigen::Vector2d mid = 0.5 * (a + goal_m), along = goal_m - a;
  sim::Obstacle branch;
  branch.kind = sim::ObstacleKind::kLowBranch;
  branch.shape = sim::Shape::kBar;
  branch.albedo = {0.14f, 0.22f, 0.30f};  // The forest's branch colour (environment.cc).
  branch.x = static_cast<float>(mid.x());
  branch.y = static_cast<float>(mid.y());
  branch.z_min = static_cast<float>(scene.branch_height_m - scene.branch_radius_m);
  branch.z_max = static_cast<float>(scene.branch_height_m + scene.branch_radius_m);
  branch.half_length = static_cast<float>(scene.branch_half_length_m);
  branch.yaw = static_cast<float>(std::atan2(along.y(), along.x()) + std::numbers::pi / 2);
  obstacles.push_back(branch);
  return static_cast<int>(obstacles.size()) - 1;
}

StatusOr<AdaptationReport> RunAdaptation(const sim::World& world, int branch, const TrialSpec& spec,
                                         const NavTrialOptions& options,
                                         const data::SampleSource& dataset,
                                         const AdaptationOptions& adaptation,
                                         robot::nav::NavModel* model, uint64_t seed) {
  CHECK(model->preset.kind == models::ModelKind::kWayfast) << model->preset.name;
  AdaptationReport report;
  report.branch = branch;
  auto drive = [&](TrialResult* out, bool* hit) {
    return Drive(world, spec, options, branch, seed, model, out, hit);
  };
  RETURN_IF_ERROR(drive(&report.before, &report.before_hit_branch));
  const RunFrames frames =
      RenderRunFrames(world, spec, options, report.before, adaptation.run_samples, seed + 1);
  const std::vector<data::Sample> run =
      LabelRunFrames(world, options, frames, adaptation.run_samples);
  report.run_samples = static_cast<int>(run.size());
  report.dataset_samples = static_cast<int>(dataset.size());
  const std::vector<sim::Frame> held_out =
      HeldOutViews(world, options, frames, adaptation.held_out_offset_m, seed + 2);
  auto predict_branch = [&]() {
    return PredictBranch(frames, run, held_out, branch, options, adaptation.obstacle_mu, model);
  };
  ASSIGN_OR_RETURN(report.branch_before, predict_branch());
  if (!report.before_hit_branch && !adaptation.update_without_hit) return report;
  const tensor::ModelState start = model->model->ToModelState();
  for (const UpdateCondition& condition : adaptation.conditions) {
    CHECK(condition.update != nullptr) << condition.name;
    RETURN_IF_ERROR(model->model->LoadModelState(start));
    ConditionReport c;
    c.name = condition.name;
    c.repeat_run = condition.repeat_run;
    const WithRun source(dataset, run, condition.repeat_run);
    c.update_samples = static_cast<int>(source.size());
    StatusOr<double> loss = condition.update(source, model);
    model->model->SetTraining(false);
    if (!loss.ok()) return loss.status().WithContext("updating the model: " + condition.name);
    c.train_loss = *loss;
    ASSIGN_OR_RETURN(c.branch, predict_branch());
    RETURN_IF_ERROR(drive(&c.after, &c.after_hit_branch));
    report.conditions.push_back(std::move(c));
  }
  return report;
}

}  // namespace fedec::nav
