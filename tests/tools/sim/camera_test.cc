#include "tools/sim/camera.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::sim {
namespace {

TEST(Camera, HorizontalFieldOfViewIs120Degrees) {
  Camera camera(CameraSpec{});
  const float f = camera.focal_px();
  EXPECT_NEAR(2 * std::atan(64.0f / f) * 180 / CV_PI, 120.0, 1e-3);
}

TEST(Camera, SitsAt37CentimetresLookingAlongTheHeading) {
  Camera camera(CameraSpec{});
  Pose2D pose{1, 2, static_cast<float>(CV_PI / 2)};
  const cv::Vec3f o = camera.Origin(pose);
  EXPECT_NEAR(o[2], 0.37f, 1e-6f);
  EXPECT_NEAR(o[0], 1.0f, 1e-5f);
  EXPECT_GT(o[1], 2.0f);
  // The centre of the image looks along +y, pitched down.
  const cv::Vec3f d = camera.Ray(pose, 48, 64);
  EXPECT_NEAR(d[0], 0.0f, 0.02f);
  EXPECT_GT(d[1], 0.9f);
  EXPECT_LT(d[2], 0.0f);
}

TEST(Camera, LeftColumnsLookLeft) {
  Camera camera(CameraSpec{});
  EXPECT_GT(camera.ColumnAzimuthMin(0), 0.9f);  // About 60 degrees to the left.
  EXPECT_LT(camera.ColumnAzimuthMax(127), -0.9f);
  EXPECT_LE(camera.ColumnAzimuthMin(10), camera.ColumnAzimuthMax(10));
}

TEST(Camera, AxialDepthIsShorterThanTheRayOffAxis) {
  Camera camera(CameraSpec{});
  EXPECT_LT(camera.AxialDepth(90, 2, 10.0f), 10.0f);
  EXPECT_NEAR(camera.AxialDepth(48, 64, 10.0f), 10.0f, 0.01f);
}

}  // namespace
}  // namespace fedec::sim
