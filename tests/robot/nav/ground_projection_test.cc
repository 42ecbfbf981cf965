#include "robot/nav/ground_projection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

constexpr double kHeight = 0.37;

// A 64 x 48 camera with the ZED2's 120 deg field of view: fx = 32 / tan(60 deg).
PinholeCamera Camera() {
  return PinholeCamera::FromHorizontalFov(64, 48, 120 * std::numbers::pi / 180);
}

// The z-depth of flat ground at 0.37 m for a level camera: rows below the horizon see the
// ground at d = h fy / (v - cy); the rest sees sky (no depth).
std::vector<float> FlatGroundDepth(const PinholeCamera& cam) {
  std::vector<float> depth(cam.width * cam.height, 0.0f);
  for (int v = 0; v < cam.height; ++v) {
    if (v <= cam.cy) continue;
    for (int u = 0; u < cam.width; ++u) depth[v * cam.width + u] = kHeight * cam.fy / (v - cam.cy);
  }
  return depth;
}

// Left half of the image 0.2, right half 0.9.
std::vector<float> HalfAndHalf(const PinholeCamera& cam) {
  std::vector<float> t(cam.width * cam.height);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) t[v * cam.width + u] = u < cam.width / 2 ? 0.2f : 0.9f;
  }
  return t;
}

TEST(GroundProjection, IntrinsicsFromTheHorizontalFieldOfView) {
  const PinholeCamera cam = Camera();
  EXPECT_NEAR(cam.fx, 32 / std::sqrt(3.0), 1e-12);
  // Exact on every CPU: fy is a copy of fx, and cx, cy halve small integers (all three).
  EXPECT_EQ(cam.fy, cam.fx);
  EXPECT_EQ(cam.cx, 31.5);
  EXPECT_EQ(cam.cy, 23.5);
}

TEST(GroundProjection, BackProjectsFlatGroundToHandComputedPoints) {
  const PinholeCamera cam = Camera();
  // Pixel (0, 47), bottom-left: d = h fy / (v - cy) = 0.37 * 18.475209 / 23.5 = 0.290886 m
  // ahead, and (cx - u) / fx * d = 31.5 * 0.37 / 23.5 = 0.495957 m to the left, on the ground.
  const double d = kHeight * cam.fy / (47 - cam.cy);
  EXPECT_NEAR(d, 0.290886, 1e-6);
  Eigen::Vector3d p = BackProject(cam, CameraMount{}, {0, 0, 0}, 0, 47, d);
  EXPECT_NEAR(p.x(), 0.290886, 1e-6);
  EXPECT_NEAR(p.y(), 0.495957, 1e-6);
  EXPECT_NEAR(p.z(), 0.0, 1e-12);
  // The robot at (2, 3) facing north: ahead is +y, left is -x.
  p = BackProject(cam, CameraMount{}, {2, 3, std::numbers::pi / 2}, 0, 47, d);
  EXPECT_NEAR(p.x(), 2 - 0.495957, 1e-6);
  EXPECT_NEAR(p.y(), 3 + 0.290886, 1e-6);
}

TEST(GroundProjection, PitchedCameraCentreRayHitsTheGroundAtHOverTanPitch) {
  const PinholeCamera cam = Camera();
  CameraMount mount;
  mount.pitch_down_rad = 0.2;
  mount.forward_m = 0.1;
  const double d = kHeight / std::sin(0.2);  // Along the optical axis to the ground.
  const Eigen::Vector3d p = BackProject(cam, mount, {0, 0, 0}, cam.cx, cam.cy, d);
  EXPECT_NEAR(p.x(), 0.1 + kHeight / std::tan(0.2), 1e-9);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.0, 1e-12);
}

TEST(GroundProjection, FlatGroundImageLandsLeftAndRightOfTheRobot) {
  const PinholeCamera cam = Camera();
  GridSpec spec{.origin_x_m = -5, .origin_y_m = -5, .resolution_m = 0.1, .cols = 100, .rows = 100};
  TraversabilityMap map(spec);
  const State robot{0, 0, 0};
  const ProjectionStats stats = ProjectToGround(HalfAndHalf(cam), FlatGroundDepth(cam), cam,
                                                CameraMount{}, robot, ProjectionOptions{}, &map);
  EXPECT_GT(stats.pixels_used, 0);
  EXPECT_GT(stats.cells_updated, 0);
  // 24 rows at or above the horizon have no depth.
  EXPECT_GE(stats.pixels_skipped, 24 * 64);
  // The bottom-left pixel's cell holds the left half's value, the bottom-right the right's.
  int col = 0, row = 0;
  ASSERT_TRUE(map.CellOf(0.290886, 0.495957, &col, &row));
  EXPECT_TRUE(map.observed(col, row));
  EXPECT_NEAR(map.cell(col, row), 0.2, 1e-6);
  ASSERT_TRUE(map.CellOf(0.290886, -0.495957, &col, &row));
  EXPECT_NEAR(map.cell(col, row), 0.9, 1e-6);
  // Behind the robot nothing is seen.
  ASSERT_TRUE(map.CellOf(-1.0, 0.0, &col, &row));
  EXPECT_FALSE(map.observed(col, row));
  EXPECT_NEAR(map.Sample(-1.0, 0.0).mu, TraversabilityMap::kDefaultUnknownMu, 1e-12);
}

TEST(GroundProjection, SkipsPointsTooHighAndDepthsOutOfRange) {
  const PinholeCamera cam = Camera();
  GridSpec spec{.origin_x_m = -5, .origin_y_m = -5, .resolution_m = 0.1, .cols = 100, .rows = 100};
  TraversabilityMap map(spec);
  std::vector<float> depth(cam.width * cam.height, 0.0f);
  depth[0] = 3.0f;         // Top-left pixel at 3 m: 0.37 + 23.5 / 18.48 * 3 = 4.2 m high.
  depth[1] = 50.0f;        // Beyond max_depth_m.
  depth[2] = NAN;          // No depth.
  depth[47 * 64] = 0.29f;  // Bottom-left, on the ground.
  const ProjectionStats stats = ProjectToGround(HalfAndHalf(cam), depth, cam, CameraMount{},
                                                {0, 0, 0}, ProjectionOptions{}, &map);
  EXPECT_EQ(stats.pixels_used, 1);
  EXPECT_EQ(stats.cells_updated, 1);
  EXPECT_EQ(stats.pixels_skipped, 64 * 48 - 1);
}

// One pixel just above the horizon sees a thin obstacle 2 m ahead (0.4 m up); one below it
// sees the ground 1.95 m ahead; a 0.5 m grid puts both in one cell.
TEST(GroundProjection, ElevatedEvidenceIsNotAveragedAwayNorErasedByLaterGround) {
  const PinholeCamera cam = Camera();
  GridSpec spec{
      .origin_x_m = -5.25, .origin_y_m = -5.25, .resolution_m = 0.5, .cols = 21, .rows = 21};
  TraversabilityMap map(spec);
  std::vector<float> depth(cam.width * cam.height, 0.0f), mu(cam.width * cam.height, 0.9f);
  const int branch = 23 * 64 + 31, ground = 27 * 64 + 31;
  depth[branch] = 2.0f;
  mu[branch] = 0.0f;
  depth[ground] = static_cast<float>(kHeight * cam.fy / (27 - cam.cy));
  ProjectionStats stats =
      ProjectToGround(mu, depth, cam, CameraMount{}, {0, 0, 0}, ProjectionOptions{}, &map);
  EXPECT_EQ(stats.pixels_used, 2);
  EXPECT_EQ(stats.elevated_pixels, 1);
  EXPECT_EQ(stats.cells_updated, 1);
  int col = 0, row = 0;
  ASSERT_TRUE(map.CellOf(2.0, 0.03, &col, &row));
  EXPECT_EQ(map.cell(col, row), 0.0);  // Not (0 + 0.9) / 2.
  EXPECT_TRUE(map.elevated(col, row));
  // A later view sees only the ground under the branch: the branch stays.
  depth[branch] = 0.0f;
  ProjectToGround(mu, depth, cam, CameraMount{}, {0, 0, 0}, ProjectionOptions{}, &map);
  EXPECT_EQ(map.cell(col, row), 0.0);
}

TEST(GroundProjection, NewestGroundViewReplacesOlderGround) {
  const PinholeCamera cam = Camera();
  GridSpec spec{.origin_x_m = -5, .origin_y_m = -5, .resolution_m = 0.1, .cols = 100, .rows = 100};
  TraversabilityMap map(spec);
  std::vector<float> depth = FlatGroundDepth(cam);
  std::vector<float> mu(cam.width * cam.height, 0.9f);
  ProjectToGround(mu, depth, cam, CameraMount{}, {0, 0, 0}, ProjectionOptions{}, &map);
  std::fill(mu.begin(), mu.end(), 0.4f);
  ProjectToGround(mu, depth, cam, CameraMount{}, {0, 0, 0}, ProjectionOptions{}, &map);
  int col = 0, row = 0;
  ASSERT_TRUE(map.CellOf(0.290886, 0.495957, &col, &row));
  EXPECT_NEAR(map.cell(col, row), 0.4, 1e-6);
  EXPECT_FALSE(map.elevated(col, row));
}

}  // namespace
}  // namespace fedec::robot::nav
