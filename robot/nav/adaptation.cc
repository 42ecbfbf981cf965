#include "robot/nav/adaptation.h"

#include <cmath>
#include <numbers>

#include "common/base/check.h"
#include "robot/nav/wayfast_predictor.h"

namespace fedec::robot::nav {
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

}  // namespace

ModelUpdate LocalUpdate(const models::TrainOptions& train) {
  return [train](const data::SampleSource& with_run, NavModel* model) -> StatusOr<double> {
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
                                         const AdaptationOptions& adaptation, NavModel* model,
                                         uint64_t seed) {
  CHECK(model->preset.kind == models::ModelKind::kWayfast) << model->preset.name;
  CHECK(adaptation.update != nullptr);
  AdaptationReport report;
  report.branch = branch;
  auto drive = [&](TrialResult* out, bool* hit) -> Status {
    WayfastPredictor predictor(model);
    const TraversabilityPredictor predict = [&](const sim::Frame& f) {
      return predictor.Predict(f);
    };
    ASSIGN_OR_RETURN(*out, RunTrial(world, spec, options, predict, seed));
    *hit = out->outcome == TrialOutcome::kCollision && out->collided_obstacle == branch;
    return OkStatus();
  };
  RETURN_IF_ERROR(drive(&report.before, &report.before_hit_branch));
  const std::vector<data::Sample> run =
      SamplesOfRun(world, spec, options, report.before, adaptation.run_samples, seed + 1);
  report.run_samples = static_cast<int>(run.size());
  report.dataset_samples = static_cast<int>(dataset.size());
  if (!run.empty()) {
    const WithRun source(dataset, run, adaptation.repeat_run);
    StatusOr<double> loss = adaptation.update(source, model);
    model->model->SetTraining(false);
    if (!loss.ok()) return loss.status().WithContext("updating the model with the run");
    report.train_loss = *loss;
  }
  RETURN_IF_ERROR(drive(&report.after, &report.after_hit_branch));
  return report;
}

}  // namespace fedec::robot::nav
