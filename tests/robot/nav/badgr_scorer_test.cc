#include "robot/nav/badgr_scorer.h"

#include "common/sim/environment.h"
#include "common/sim/rng.h"
#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(ResampleActions, ConstantControlsStayTheSame) {
  const ControlSequence c(25, Control{0.8, -0.4});
  const auto a = ResampleActions(c, 0.1, 0.25, 8);
  ASSERT_EQ(a.size(), 8u);
  for (const auto& x : a) {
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

TEST(BadgrScorer, ScoresEveryCandidateWithAProbabilityAndAgreesWithItself) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel("badgr-lite", 3);
  ASSERT_TRUE(m.ok());
  StatusOr<NavModel> model = NavModelFromState((*m)->ToModelState());
  ASSERT_TRUE(model.ok());
  BadgrScorer scorer(&*model, 0.1);
  sim::Rng rng(2);
  const auto world = sim::BuildWorld(sim::Environment::kParking, rng);
  const sim::Frame f = sim::Render(*world, sim::Camera(sim::CameraSpec{}), {0, 0, 0}, rng);
  std::vector<ControlSequence> candidates = ArcCandidates(25, ControlLimits{}, {0.5, 1.0});
  candidates.push_back(candidates.front());
  std::vector<double> p(candidates.size(), -1);
  ASSERT_TRUE(scorer.Score(f, candidates, p).ok());
  for (double x : p) {
    EXPECT_GE(x, 0.0);
    EXPECT_LE(x, 1.0);
  }
  EXPECT_DOUBLE_EQ(p.front(), p.back());  // The same sequence, the same frame.
  EXPECT_NE(p[0], p[1]);                  // The actions reach the network.
  sim::Frame blank;
  EXPECT_FALSE(scorer.Score(blank, candidates, p).ok());
}

}  // namespace
}  // namespace fedec::robot::nav
