#include "tools/nav/nav_trial.h"

#include <cmath>

#include "tools/sim/rng.h"
#include "tools/sim/terrain.h"
#include "gtest/gtest.h"
#include "tools/nav/oracle_traversability.h"
#include "tests/tools/nav/test_worlds.h"

namespace fedec::nav {
namespace {

constexpr robot::nav::GeodeticPoint kDatum{40.1106, -88.2073, 220};

using testing::LawnWithATree;

TEST(OracleTraversability, ObstaclePixelsAreZeroGroundIsTheTerrainsMuSkyIsNan) {
  const auto world = LawnWithATree();
  const sim::Camera camera{sim::CameraSpec{}};
  sim::Rng rng(1);
  const sim::Frame f = sim::Render(*world, camera, {-3, 0.2f, 0}, rng);
  const std::vector<float> mu = OracleTraversability(*world, f);
  int obstacle = 0, ground = 0, sky = 0;
  for (int r = 0; r < f.hit_kind.rows; ++r) {
    for (int c = 0; c < f.hit_kind.cols; ++c) {
      const float m = mu[static_cast<size_t>(r) * f.hit_kind.cols + c];
      switch (static_cast<sim::Hit::Kind>(f.hit_kind.at<uint8_t>(r, c))) {
        case sim::Hit::Kind::kObstacle:
          EXPECT_EQ(m, 0.0f);
          ++obstacle;
          break;
        case sim::Hit::Kind::kGround:
          // Exact on every CPU: a ground pixel's mu is copied from the terrain table.
          EXPECT_EQ(m, sim::Terrain(sim::TerrainId::kGrass).mu);
          ++ground;
          break;
        case sim::Hit::Kind::kSky:
          EXPECT_TRUE(std::isnan(m));
          ++sky;
          break;
      }
    }
  }
  EXPECT_GT(obstacle, 0);
  EXPECT_GT(ground, 0);
  EXPECT_GT(sky, 0);
}

TEST(NavTrial, OracleReachesAGpsGoalAroundATreeOnTheLine) {
  const auto world = LawnWithATree();
  StatusOr<robot::nav::LocalFrame> frame = robot::nav::LocalFrame::Create(kDatum);
  ASSERT_TRUE(frame.ok());
  TrialSpec spec;
  spec.start = {-6, 0, 0};
  spec.goal = frame->ToGeodetic({6, 0, 0});
  spec.datum = kDatum;
  spec.timeout_s = 40;
  const NavTrialOptions options;
  const TraversabilityPredictor oracle = [&world](const sim::Frame& f) {
    return StatusOr<std::vector<float>>(OracleTraversability(*world, f));
  };
  StatusOr<TrialResult> r = RunTrial(*world, spec, options, oracle, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, TrialOutcome::kReached) << TrialOutcomeName(r->outcome);
  EXPECT_NEAR(r->goal_m.x(), 6.0, 1e-6);
  double closest = 1e9;
  for (const sim::Pose2D& p : r->path) closest = std::min(closest, std::hypot(p.x, p.y - 0.2));
  EXPECT_GT(closest, 0.4 + options.robot.radius_m);
  EXPECT_LT(r->path_m, 14.0);
}

TEST(NavTrial, StopsAtTheFirstCollisionWhenThePredictorSeesNothing) {
  const auto world = LawnWithATree();
  StatusOr<robot::nav::LocalFrame> frame = robot::nav::LocalFrame::Create(kDatum);
  ASSERT_TRUE(frame.ok());
  TrialSpec spec;
  spec.start = {-3, 0.2f, 0};
  spec.goal = frame->ToGeodetic({6, 0.2, 0});
  spec.datum = kDatum;
  spec.timeout_s = 20;
  // A model that thinks everything is open ground drives straight into the tree.
  const TraversabilityPredictor blind = [](const sim::Frame& f) {
    return StatusOr<std::vector<float>>(std::vector<float>(f.depth.total(), 1.0f));
  };
  StatusOr<TrialResult> r = RunTrial(*world, spec, NavTrialOptions{}, blind, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, TrialOutcome::kCollision);
  EXPECT_LT(r->path.back().x, 0.0);
}

TEST(NavTrial, PassesThePredictorsErrorOn) {
  const auto world = LawnWithATree();
  TrialSpec spec;
  spec.datum = kDatum;
  spec.goal = kDatum;
  const TraversabilityPredictor failing = [](const sim::Frame&) {
    return StatusOr<std::vector<float>>(UnavailableError("model not loaded"));
  };
  spec.start = {-6, 0, 0};
  StatusOr<TrialResult> r = RunTrial(*world, spec, NavTrialOptions{}, failing, 3);
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace fedec::nav
