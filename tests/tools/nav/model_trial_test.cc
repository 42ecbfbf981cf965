// The model-driven trial path end to end: a model trained for a few steps on the synthetic
// fleet's data, saved as a weight blob, loaded back with its preset inferred, drives the
// closed loop. Plumbing and shapes, not success rates: a few Adam steps teach nothing.
#include <filesystem>

#include "common/models/trainer.h"
#include "tools/sim/robot_data.h"
#include "gtest/gtest.h"
#include "proto_bin/blob_file.h"
#include "robot/nav/badgr_scorer.h"
#include "robot/nav/nav_model.h"
#include "tools/nav/nav_trial.h"
#include "robot/nav/wayfast_predictor.h"
#include "tools/nav/sim_camera_frame.h"
#include "tests/tools/nav/generated_frames.h"

namespace fedec::nav {
namespace {

constexpr robot::nav::GeodeticPoint kDatum{40.1106, -88.2073, 220};

// Trains `preset` for a few steps, saves it, and loads it as the nav command does.
robot::nav::NavModel TrainedAndReloaded(const std::string& preset) {
  StatusOr<std::unique_ptr<models::Model>> model = models::MakeModel(preset, 1);
  CHECK(model.ok());
  models::TrainOptions o;
  o.batch_size = 2;
  o.validation_fraction = 0;
  o.learning_rate = 1e-3f;
  StatusOr<models::PresetInfo> info = models::FindPreset(preset);
  CHECK(info.ok());
  models::Trainer trainer(model->get(), *info, o);
  StatusOr<models::TrainReport> report =
      trainer.Train(testing::GeneratedFrames(sim::Environment::kForest, 5, 4));
  CHECK(report.ok()) << report.status().ToString();
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / ("model_trial_" + preset + ".blob")).string();
  CHECK(proto::WriteBlobFile(path, (*model)->ToModelState()).ok());
  StatusOr<robot::nav::NavModel> loaded = robot::nav::LoadNavModel(path);
  CHECK(loaded.ok()) << loaded.status().ToString();
  CHECK_EQ(loaded->preset.name, preset);
  return std::move(*loaded);
}

TrialSpec ShortTrial(double timeout_s) {
  StatusOr<robot::nav::LocalFrame> frame = robot::nav::LocalFrame::Create(kDatum);
  CHECK(frame.ok());
  TrialSpec spec;
  spec.start = {-10, 0, 0};
  spec.goal = frame->ToGeodetic({10, 0, 0});
  spec.datum = kDatum;
  spec.timeout_s = timeout_s;
  return spec;
}

std::unique_ptr<sim::World> Forest() {
  sim::Rng rng(11);
  return sim::BuildWorld(sim::Environment::kForest, rng);
}

TEST(ModelTrial, ATrainedWayfastDrivesTheMpcLoopFromItsBlob) {
  robot::nav::NavModel model = TrainedAndReloaded("wayfast-lite");
  robot::nav::WayfastPredictor predictor(&model);
  const TraversabilityPredictor predict = [&](const sim::Frame& f) {
    return predictor.Predict(ToCameraFrame(f));
  };
  NavTrialOptions options;
  options.predict_every_steps = 4;
  const auto world = Forest();
  StatusOr<TrialResult> r = RunTrial(*world, ShortTrial(2.0), options, predict, 7);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GT(r->steps, 0);
  EXPECT_EQ(r->plan_ms.size(), static_cast<size_t>(r->steps));
  EXPECT_EQ(r->predict_ms.size(), static_cast<size_t>((r->steps + 3) / 4));
  EXPECT_EQ(r->path.size(), static_cast<size_t>(r->steps));
  if (r->outcome == TrialOutcome::kTimeout) {
    EXPECT_EQ(r->steps, 20);
  }
}

TEST(ModelTrial, ATrainedBadgrDrivesTheSamplingLoopFromItsBlob) {
  robot::nav::NavModel model = TrainedAndReloaded("badgr-lite");
  robot::nav::SamplingOptions sampling;
  sampling.random_samples = 8;
  // A model trained for a few steps sees collisions everywhere; with its p read at the
  // distance driven (the default) standing still would win, and nothing would be driven.
  robot::nav::BadgrScorerOptions scorer_options;
  scorer_options.match_distance = false;
  robot::nav::BadgrScorer scorer(&model, sampling.dt_s, scorer_options);
  int frames = 0;
  const FrameCollisionScorer score = [&](const sim::Frame& f, const robot::nav::State&,
                                         std::span<const robot::nav::ControlSequence> c,
                                         std::span<double> p) {
    ++frames;
    return scorer.Score(ToCameraFrame(f), c, p);
  };
  NavTrialOptions options;
  options.predict_every_steps = 5;
  const auto world = Forest();
  StatusOr<TrialResult> r = RunSamplingTrial(*world, ShortTrial(2.0), options, sampling, score, 7);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GT(r->steps, 0);
  EXPECT_EQ(frames, (r->steps + 4) / 5);  // One plan (and frame) per 5 steps driven.
  EXPECT_EQ(r->plan_ms.size(), static_cast<size_t>(frames));
  EXPECT_GT(r->path_m, 0.0);
}

}  // namespace
}  // namespace fedec::nav
