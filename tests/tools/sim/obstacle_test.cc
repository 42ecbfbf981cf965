#include "tools/sim/obstacle.h"

#include "tools/sim/world.h"
#include "gtest/gtest.h"

namespace fedec::sim {
namespace {

Obstacle MakeCylinder() {
  Obstacle o;
  o.shape = Shape::kCylinder;
  o.x = 5;
  o.y = 0;
  o.radius = 0.5f;
  o.z_min = 0;
  o.z_max = 3;
  return o;
}

TEST(Obstacle, RayHitsCylinderFrontAtTheExpectedDistance) {
  auto hit = MakeCylinder().Intersect({0, 0, 1}, {1, 0, 0}, 100);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 4.5f, 1e-4f);
  EXPECT_NEAR(hit->normal[0], -1.0f, 1e-4f);
}

TEST(Obstacle, RayPassesOverAShortCylinder) {
  Obstacle o = MakeCylinder();
  o.z_max = 0.5f;
  EXPECT_FALSE(o.Intersect({0, 0, 1}, {1, 0, 0}, 100).has_value());
}

TEST(Obstacle, RotatedBoxIsHitOnItsFace) {
  Obstacle o;
  o.shape = Shape::kBox;
  o.x = 4;
  o.half_x = 2;
  o.half_y = 1;
  o.z_max = 1.5f;
  o.yaw = static_cast<float>(CV_PI / 2);  // Now 2 m deep along y, 1 m along x.
  auto hit = o.Intersect({0, 0, 0.5f}, {1, 0, 0}, 100);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 3.0f, 1e-4f);
}

TEST(Obstacle, EllipsoidBushIsHit) {
  Obstacle o;
  o.shape = Shape::kEllipsoid;
  o.x = 3;
  o.half_x = 1;
  o.half_y = 0.5f;
  o.z_min = 0;
  o.z_max = 1;
  auto hit = o.Intersect({0, 0, 0.5f}, {1, 0, 0}, 100);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 2.0f, 1e-4f);
}

Obstacle LowBranch(float height) {
  Obstacle o;
  o.kind = ObstacleKind::kLowBranch;
  o.shape = Shape::kBar;
  o.x = 3;
  o.y = 0;
  o.yaw = static_cast<float>(CV_PI / 2);  // Across the x axis.
  o.half_length = 2;
  o.z_min = height - 0.05f;
  o.z_max = height + 0.05f;
  return o;
}

TEST(Obstacle, LowBranchStopsTheBodyButTheGroundUnderItStaysVisible) {
  World world("test", 10, 0.5f, 1);
  world.obstacles().push_back(LowBranch(0.35f));
  EXPECT_EQ(world.TouchedObstacle(2.8f, 0, 0.3f, 0.45f), 0);
  // A ray from the camera down to the ground just under the branch meets the ground.
  const cv::Vec3f origin(2.0f, 0, 0.37f);
  const cv::Vec3f dir = cv::normalize(cv::Vec3f(1.0f, 0, -0.37f));
  Hit hit = world.CastRay(origin, dir, 50);
  EXPECT_EQ(hit.kind, Hit::Kind::kGround);
  EXPECT_NEAR(hit.point[0], 3.0f, 1e-3f);
}

TEST(Obstacle, HighBranchDoesNotStopTheBody) {
  EXPECT_FALSE(LowBranch(1.0f).TouchesBody(3.0f, 0, 0.3f, 0.45f));
}

TEST(World, CastRayReturnsTheNearestOfGroundAndObstacles) {
  World world("test", 10, 0.5f, 1);
  world.obstacles().push_back(MakeCylinder());
  Hit forward = world.CastRay({0, 0, 0.37f}, {1, 0, 0}, 50);
  EXPECT_EQ(forward.kind, Hit::Kind::kObstacle);
  EXPECT_EQ(forward.obstacle, 0);
  Hit down = world.CastRay({0, 0, 0.37f}, cv::normalize(cv::Vec3f(1, 0, -1)), 50);
  EXPECT_EQ(down.kind, Hit::Kind::kGround);
  Hit up = world.CastRay({0, 0, 0.37f}, cv::normalize(cv::Vec3f(-1, 0, 1)), 50);
  EXPECT_EQ(up.kind, Hit::Kind::kSky);
}

TEST(World, SortedCastMatchesTheFullCast) {
  World world("test", 10, 0.5f, 1);
  std::vector<RayCandidate> candidates;
  for (int i = 0; i < 6; ++i) {
    Obstacle o = MakeCylinder();
    o.x = 2.0f + i;
    o.y = (i % 2) ? 0.3f : -0.3f;
    o.radius = 0.2f;
    world.obstacles().push_back(o);
    candidates.push_back({i, o.x - o.radius - 0.5f});
  }
  for (float z = -0.5f; z <= 0.5f; z += 0.1f) {
    const cv::Vec3f dir = cv::normalize(cv::Vec3f(1, 0.05f, z));
    Hit a = world.CastRay({0, 0, 0.37f}, dir, 50);
    Hit b = world.CastRaySorted({0, 0, 0.37f}, dir, 50, candidates);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.obstacle, b.obstacle);
    // FLOAT_EQ suffices on every CPU: both casts take t from TestObstacle on one ray and obstacle.
    EXPECT_FLOAT_EQ(a.t, b.t);
  }
}

}  // namespace
}  // namespace fedec::sim
