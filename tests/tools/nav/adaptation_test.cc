#include "tools/nav/adaptation.h"

#include <cmath>
#include <string>

#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "tools/sim/robot_data.h"
#include "gtest/gtest.h"
#include "tools/nav/run_samples.h"

namespace fedec::nav {
namespace {

constexpr robot::nav::GeodeticPoint kDatum{40.1106, -88.2073, 220};

struct Scene {
  std::unique_ptr<sim::World> world;
  int branch = -1;
  TrialSpec spec;
};

Scene BranchAcrossTheLine(double timeout_s) {
  Scene s;
  sim::Rng rng(21);
  s.world = sim::BuildWorld(sim::Environment::kForest, rng);
  StatusOr<robot::nav::LocalFrame> frame = robot::nav::LocalFrame::Create(kDatum);
  CHECK(frame.ok());
  s.spec.start = {-5, 0, 0};
  s.spec.goal = frame->ToGeodetic({5, 0, 0});
  s.spec.datum = kDatum;
  s.spec.timeout_s = timeout_s;
  s.branch = PlaceLowBranch(s.spec.start, {5, 0}, BranchScene{}, s.world.get());
  return s;
}

// A model that sees open ground everywhere drives straight on.
const TraversabilityPredictor kBlind = [](const sim::Frame& f) {
  return StatusOr<std::vector<float>>(std::vector<float>(f.depth.total(), 1.0f));
};

TEST(PlaceLowBranch, ClearsTheCorridorAndTheBranchStopsARobotDrivingStraight) {
  Scene s = BranchAcrossTheLine(80);
  const sim::Obstacle& b = s.world->obstacles()[static_cast<size_t>(s.branch)];
  EXPECT_EQ(b.kind, sim::ObstacleKind::kLowBranch);
  EXPECT_LT(b.z_min, NavTrialOptions{}.robot.height_m);  // The body cannot pass under it.
  for (size_t i = 0; i + 1 < s.world->obstacles().size(); ++i) {
    const sim::Obstacle& o = s.world->obstacles()[i];
    if (std::abs(o.x) <= 5) {
      EXPECT_GT(std::abs(o.y), 3.0 + o.BoundRadius()) << "obstacle " << i;
    }
  }
  StatusOr<TrialResult> r = RunTrial(*s.world, s.spec, NavTrialOptions{}, kBlind, 1);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, TrialOutcome::kCollision);
  EXPECT_EQ(r->collided_obstacle, s.branch);
}

TEST(SamplesOfRun, LabelTheDrivenGroundWithItsMuAndTheBranchItHitWithZero) {
  Scene s = BranchAcrossTheLine(80);
  const NavTrialOptions options;
  StatusOr<TrialResult> r = RunTrial(*s.world, s.spec, options, kBlind, 1);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->outcome, TrialOutcome::kCollision);
  RunSampleOptions o;
  o.every_steps = 5;
  const std::vector<data::Sample> samples = SamplesOfRun(*s.world, s.spec, options, *r, o, 2);
  EXPECT_EQ(samples.size(), static_cast<size_t>((r->steps + 4) / 5));
  // The first frame sees the driven ground ahead: path pixels with a non-zero mu.
  const data::Sample& first = samples.front();
  EXPECT_GT(cv::countNonZero(first.path), 0);
  EXPECT_GT(cv::countNonZero(first.mu), 0);
  // The last frame, just before the collision, sees the branch: path pixels with mu 0.
  const data::Sample& last = samples.back();
  cv::Mat zero_on_path = (last.path == 255) & (last.mu == 0);
  EXPECT_GT(cv::countNonZero(zero_on_path), 0);
  EXPECT_EQ(last.color.size(), cv::Size(options.camera.width, options.camera.height));
}

class TinyDataset : public data::SampleSource {
 public:
  TinyDataset() {
    sim::RobotDataOptions o;
    o.seed = 2;
    sim::RobotDataGenerator generator(o);
    for (int i = 0; i < 4; ++i) samples_.push_back(generator.Next().sample);
  }
  size_t size() const override { return samples_.size(); }
  StatusOr<data::Sample> Get(size_t i) const override { return samples_[i]; }

 private:
  std::vector<data::Sample> samples_;
};

struct TinySetup {
  StatusOr<robot::nav::NavModel> model =
      robot::nav::NavModelFromState((*models::MakeModel("wayfast-lite", 1))->ToModelState());
  NavTrialOptions options;
  AdaptationOptions adaptation;
  TinyDataset dataset;
  TinySetup() {
    CHECK(model.ok()) << model.status();
    options.predict_every_steps = 5;
    adaptation.run_samples.every_steps = 5;
  }
  void AddLocalCondition(const std::string& name, int repeat) {
    models::TrainOptions train;
    train.epochs = 1;
    train.batch_size = 4;
    train.validation_fraction = 0;
    adaptation.conditions.push_back({name, repeat, LocalUpdate(train)});
  }
};

TEST(RunAdaptation, ARunThatMissesTheBranchIsNotAnAdaptationCaseAndMakesNoUpdate) {
  Scene s = BranchAcrossTheLine(1.5);  // Too short to reach the branch.
  TinySetup t;
  t.AddLocalCondition("local", 2);
  const tensor::ModelState before = t.model->model->ToModelState();
  StatusOr<AdaptationReport> r =
      RunAdaptation(*s.world, s.branch, s.spec, t.options, t.dataset, t.adaptation, &*t.model, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->before_hit_branch);
  EXPECT_TRUE(r->conditions.empty());
  // Exact on every CPU: a run that misses the branch makes no update; the weights are untouched.
  EXPECT_EQ(t.model->model->ToModelState(), before);
  // The branch, 5 m ahead, is in view from the start: its pixels are read before.
  EXPECT_EQ(r->branch_before.all.frames(), r->run_samples);
  EXPECT_GT(r->branch_before.all.pixels(), 0);
  EXPECT_LE(r->branch_before.labelled.pixels(), r->branch_before.all.pixels());
  EXPECT_EQ(r->branch_before.held_out.frames(), 2 * r->run_samples);  // Left and right.
  EXPECT_GT(r->branch_before.held_out.pixels(), 0);
}

TEST(RunAdaptation, EachConditionStartsFromTheSameModelAndDrivesAgain) {
  Scene s = BranchAcrossTheLine(1.5);
  TinySetup t;
  t.adaptation.update_without_hit = true;
  t.AddLocalCondition("local", 2);
  t.AddLocalCondition("local_again", 2);  // The same update: the same model after it.
  t.AddLocalCondition("local_norun", 0);
  const tensor::ModelState before = t.model->model->ToModelState();
  StatusOr<AdaptationReport> r =
      RunAdaptation(*s.world, s.branch, s.spec, t.options, t.dataset, t.adaptation, &*t.model, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->dataset_samples, 4);
  EXPECT_EQ(r->run_samples, (r->before.steps + 4) / 5);
  ASSERT_EQ(r->conditions.size(), 3u);
  const ConditionReport &a = r->conditions[0], &b = r->conditions[1], &none = r->conditions[2];
  EXPECT_EQ(a.update_samples, 4 + 2 * r->run_samples);
  EXPECT_EQ(none.update_samples, 4);
  EXPECT_GT(a.after.steps, 0);
  EXPECT_TRUE(std::isfinite(a.train_loss));
  // Exact on every CPU: both conditions run the same code on the same inputs (and the mean below).
  EXPECT_EQ(a.train_loss, b.train_loss);
  EXPECT_EQ(a.branch.all.pixels(), r->branch_before.all.pixels());  // The same frames.
  EXPECT_EQ(a.branch.all.mean_mu_hat(), b.branch.all.mean_mu_hat());
  EXPECT_NE(a.branch.all.mean_mu_hat(), r->branch_before.all.mean_mu_hat());  // It learnt.
  EXPECT_NE(none.branch.all.mean_mu_hat(), a.branch.all.mean_mu_hat());
  EXPECT_EQ(a.branch.held_out.pixels(), r->branch_before.held_out.pixels());
  EXPECT_NE(t.model->model->ToModelState(), before);  // The updates changed the model.
}

}  // namespace
}  // namespace fedec::nav
