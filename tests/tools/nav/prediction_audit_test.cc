#include "tools/nav/prediction_audit.h"

#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "gtest/gtest.h"
#include "tools/nav/oracle_traversability.h"

namespace fedec::nav {
namespace {

TEST(PredictionAudit, ThePerfectPredictionHasNoErrorAndABlindOneIsOffByTheTruth) {
  sim::Rng rng(3);
  const auto world = sim::BuildWorld(sim::Environment::kForest, rng);
  const sim::Frame f = sim::Render(*world, sim::Camera(sim::CameraSpec{}), {0, 0, 0.5f}, rng);
  const std::vector<float> oracle = OracleTraversability(*world, f);
  PredictionAudit perfect(20, 0.5);
  perfect.Add(f, oracle, oracle);
  ASSERT_GT(perfect.ground_pixels(), 0);
  EXPECT_EQ(perfect.ground_mean_abs_error(), 0.0);
  EXPECT_EQ(perfect.obstacle_mean_prediction(), 0.0);
  EXPECT_EQ(perfect.obstacle_share_below_obstacle_mu(), 1.0);

  // "Everything is open ground": off by 1 - mu on the ground, by 1 on obstacles.
  PredictionAudit blind(20, 0.5);
  const std::vector<float> ones(oracle.size(), 1.0f);
  blind.Add(f, ones, oracle);
  double expected = 0;
  int64_t n = 0;
  for (int r = 0; r < f.depth.rows; ++r) {
    for (int c = 0; c < f.depth.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * f.depth.cols + c;
      const auto kind = static_cast<sim::Hit::Kind>(f.hit_kind.at<uint8_t>(r, c));
      if (kind != sim::Hit::Kind::kGround || f.depth.at<uint16_t>(r, c) == 0) continue;
      expected += 1 - oracle[i];
      ++n;
    }
  }
  EXPECT_EQ(blind.ground_pixels(), n);
  EXPECT_NEAR(blind.ground_mean_abs_error(), expected / n, 1e-9);
  EXPECT_NEAR(blind.ground_mean_signed_error(), expected / n, 1e-9);
  ASSERT_GT(blind.obstacle_pixels(), 0);
  EXPECT_EQ(blind.obstacle_mean_prediction(), 1.0);
  EXPECT_EQ(blind.obstacle_share_below_obstacle_mu(), 0.0);
}

}  // namespace
}  // namespace fedec::nav
