#include "robot/nav/badgr_scorer.h"

#include <array>
#include <cmath>
#include <vector>

#include "common/models/batch_builder.h"
#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "tools/sim/renderer.h"
#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(ResampleActions, ConstantControlsStayTheSame) {
  const ControlSequence c(25, Control{0.8, -0.4});
  const auto a = ResampleActions(c, 0.1, 0.25, 8);
  ASSERT_EQ(a.size(), 8u);
  for (const auto& x : a) {
    // FLOAT_EQ suffices on every CPU: a few double products summed, one rounding to float (both).
    EXPECT_FLOAT_EQ(x[0], 0.8f);
    EXPECT_FLOAT_EQ(x[1], -0.4f);
  }
}

TEST(ResampleActions, AveragesOverEachActionsIntervalAndHoldsTheLastControl) {
  ControlSequence c;
  for (int k = 0; k < 5; ++k) c.push_back({0.1 * k, -0.1 * k});  // 0.5 s of ramp.
  const auto a = ResampleActions(c, 0.1, 0.25, 3);
  ASSERT_EQ(a.size(), 3u);
  // [0, 0.25): 0.1 s of 0, 0.1 s of 0.1, 0.05 s of 0.2 -> 0.02 / 0.25.
  EXPECT_NEAR(a[0][0], 0.08, 1e-6);
  // [0.25, 0.5): 0.05 s of 0.2, 0.1 s of 0.3, 0.1 s of 0.4 -> 0.08 / 0.25.
  EXPECT_NEAR(a[1][0], 0.32, 1e-6);
  EXPECT_NEAR(a[1][1], -0.32, 1e-6);
  // [0.5, 0.75): past the end, the last control (0.4) held.
  EXPECT_NEAR(a[2][0], 0.4, 1e-6);
}

using Actions = std::vector<std::array<float, 2>>;
const std::vector<double> kCurve = {0.1, 0.2, 0.4, 0.8};  // A model's cumulative p.

TEST(DistanceMatchedP, AtTheTrainedSpeedsThePIsUnchanged) {
  const Actions a = {{0.75f, 0.3f}, {1.0f, 0}, {1.25f, -1}, {0.9f, 0}};
  const std::vector<double> p = DistanceMatchedP(a, kCurve, 0.25, 0.75, 1.25);
  for (size_t t = 0; t < p.size(); ++t) EXPECT_NEAR(p[t], kCurve[t], 1e-12) << t;
}

TEST(DistanceMatchedP, StandingStillCannotCollide) {
  const Actions a(4, {0.0f, 1.0f});  // Turning on the spot.
  for (double p : DistanceMatchedP(a, kCurve, 0.25, 0.75, 1.25)) EXPECT_EQ(p, 0.0);
}

TEST(DistanceMatchedP, HalfTheSlowestTrainedSpeedReadsTheCurveAtHalfTheDistance) {
  // 0.375 m/s drives in two steps what the model's clamped 0.75 m/s drives in one.
  const Actions a(4, {0.375f, 0.0f});
  const std::vector<double> p = DistanceMatchedP(a, kCurve, 0.25, 0.75, 1.25);
  EXPECT_NEAR(p[0], 0.05, 1e-9);  // Half way to the first step's 0.1.
  EXPECT_NEAR(p[1], 0.1, 1e-9);
  EXPECT_NEAR(p[2], 0.15, 1e-9);
  EXPECT_NEAR(p[3], 0.2, 1e-9);
}

TEST(DistanceMatchedP, StoppingAfterAStepKeepsThatStepsP) {
  const Actions a = {{1.0f, 0}, {0, 0}, {0, 0}, {0, 0}};
  const std::vector<double> p = DistanceMatchedP(a, kCurve, 0.25, 0.75, 1.25);
  EXPECT_NEAR(p[0], 0.1, 1e-12);
  for (size_t t = 1; t < 4; ++t) EXPECT_NEAR(p[t], 0.1, 1e-12) << t;
}

TEST(BadgrScorer, ScoresEveryStepOfEveryCandidateMonotonicallyAndAgreesWithItself) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel("badgr-lite", 3);
  ASSERT_TRUE(m.ok());
  StatusOr<NavModel> model = NavModelFromState((*m)->ToModelState());
  ASSERT_TRUE(model.ok());
  BadgrScorer scorer(&*model, 0.25);
  ASSERT_EQ(scorer.horizon(), 8);
  sim::Rng rng(2);
  const auto world = sim::BuildWorld(sim::Environment::kParking, rng);
  const sim::Frame rendered = sim::Render(*world, sim::Camera(sim::CameraSpec{}), {0, 0, 0}, rng);
  const CameraFrame f{rendered.color, rendered.depth};
  std::vector<ControlSequence> candidates = ArcCandidates(8, ControlLimits{}, {0.5, 1.0});
  candidates.push_back(candidates.front());
  std::vector<double> p(candidates.size() * 8, -1);
  ASSERT_TRUE(scorer.Score(f, candidates, p).ok());
  for (size_t i = 0; i < candidates.size(); ++i) {
    for (size_t t = 0; t < 8; ++t) {
      EXPECT_GE(p[i * 8 + t], 0.0);
      EXPECT_LE(p[i * 8 + t], 1.0);
      if (t > 0) {
        EXPECT_GE(p[i * 8 + t], p[i * 8 + t - 1]);  // Collided at or before t.
      }
    }
  }
  const size_t last = candidates.size() - 1;
  // The last candidate repeats the first in another batch row, and Eigen's kernels may sum
  // a row inside a group of rows or alone in another order (its AVX-512 kernel halves a
  // group's sums), so the copy agrees to rounding only. Each LSTM gate is a float dot
  // product of 16 + 64 terms of order 1: off by at most 80 x 2^-24 ~ 5e-6 (gamma_80) a
  // step, at most 8 steps of tanh and sigmoid (slopes <= 1) to the output, whose sigmoid
  // has slope <= 1/4: |dp| < 1e-5. 1e-4 leaves a factor 10 for the head's products.
  for (size_t t = 0; t < 8; ++t) EXPECT_NEAR(p[t], p[last * 8 + t], 1e-4);  // Same sequence.
  EXPECT_NE(p[7], p[15]);  // The actions reach the network.
  CameraFrame blank;
  EXPECT_FALSE(scorer.Score(blank, candidates, p).ok());
}

TEST(BadgrScorer, SharingTheFrameGivesWhatOneFramePerCandidateGives) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel("badgr-lite", 4);
  ASSERT_TRUE(m.ok());
  StatusOr<NavModel> model = NavModelFromState((*m)->ToModelState());
  ASSERT_TRUE(model.ok());
  BadgrScorerOptions raw;
  raw.training_positive_rate = 0;  // The network's own sigmoid, as the trainer computes it.
  BadgrScorer scorer(&*model, 0.25, raw);
  sim::Rng rng(3);
  const auto world = sim::BuildWorld(sim::Environment::kForest, rng);
  const sim::Frame rendered = sim::Render(*world, sim::Camera(sim::CameraSpec{}), {0, 0, 0}, rng);
  const CameraFrame f{rendered.color, rendered.depth};
  const std::vector<ControlSequence> candidates = ArcCandidates(8, ControlLimits{}, {0.5, 1.0});
  std::vector<double> shared(candidates.size() * 8);
  ASSERT_TRUE(scorer.Score(f, candidates, shared).ok());
  // The same through the trainer's batch of one frame per sequence.
  models::BatchBuilder builder(model->preset, {}, models::CollisionWeighting::kNone);
  std::vector<data::Sample> samples(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    samples[i].color = f.color;
    samples[i].actions = ResampleActions(candidates[i], 0.25, 0.25, 8);
    samples[i].collision.assign(8, 0);
    samples[i].done.assign(8, 0);
  }
  models::Batch batch;
  ASSERT_TRUE(builder.Build(samples, nullptr, &batch).ok());
  const models::Tensor& logits = model->model->Forward(batch);
  for (size_t i = 0; i < candidates.size(); ++i) {
    float top = -INFINITY;
    for (size_t t = 0; t < 8; ++t) {
      top = std::max(top, logits[static_cast<int64_t>(i * 8 + t)]);
      EXPECT_NEAR(shared[i * 8 + t], 1 / (1 + std::exp(-static_cast<double>(top))), 1e-6);
    }
  }
}

TEST(BadgrScorer, ThePriorCorrectionShiftsEveryLogitByTheLogOddsOfTheDatasRate) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel("badgr-lite", 4);
  ASSERT_TRUE(m.ok());
  StatusOr<NavModel> model = NavModelFromState((*m)->ToModelState());
  ASSERT_TRUE(model.ok());
  BadgrScorerOptions balanced, corrected;
  balanced.training_positive_rate = 0.5;  // log(0.5 / 0.5) = 0: no shift.
  corrected.training_positive_rate = 0.1;
  BadgrScorer a(&*model, 0.25, balanced), b(&*model, 0.25, corrected);
  sim::Rng rng(5);
  const auto world = sim::BuildWorld(sim::Environment::kForest, rng);
  const sim::Frame rendered = sim::Render(*world, sim::Camera(sim::CameraSpec{}), {0, 0, 0}, rng);
  const CameraFrame f{rendered.color, rendered.depth};
  const std::vector<ControlSequence> candidates = ArcCandidates(8, ControlLimits{}, {1.0});
  std::vector<double> pa(candidates.size() * 8), pb(pa.size());
  ASSERT_TRUE(a.Score(f, candidates, pa).ok());
  ASSERT_TRUE(b.Score(f, candidates, pb).ok());
  const auto logit = [](double p) { return std::log(p / (1 - p)); };
  for (size_t k = 0; k < pa.size(); ++k) {
    EXPECT_NEAR(logit(pb[k]) - logit(pa[k]), std::log(0.1 / 0.9), 1e-4) << k;
  }
}

}  // namespace
}  // namespace fedec::robot::nav
