#include "tools/nav/obstacle_prediction.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::nav {
namespace {

constexpr int kBranch = 7;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A one-row frame: per pixel, the obstacle it shows (-1: ground) and its depth in mm.
sim::Frame RowFrame(const std::vector<int>& obstacle, const std::vector<int>& depth_mm) {
  const int w = static_cast<int>(obstacle.size());
  sim::Frame f;
  f.depth = cv::Mat(1, w, CV_16UC1);
  f.obstacle = cv::Mat(1, w, CV_32SC1);
  for (int c = 0; c < w; ++c) {
    f.obstacle.at<int32_t>(0, c) = obstacle[static_cast<size_t>(c)];
    f.depth.at<uint16_t>(0, c) = static_cast<uint16_t>(depth_mm[static_cast<size_t>(c)]);
  }
  return f;
}

TEST(ObstaclePrediction, AveragesTheObstaclesPixelsAndCountsThoseStrictlyBelowTheThreshold) {
  ObstaclePrediction p(kBranch, 20.0, 0.15);
  const sim::Frame f =
      RowFrame({kBranch, kBranch, -1, kBranch, kBranch}, {3000, 4000, 2000, 5000, 6000});
  const std::vector<float> mu_hat = {0.10f, 0.15f, 0.0f, 0.05f, 0.90f};
  p.Add(f, mu_hat);
  EXPECT_EQ(p.frames(), 1);
  EXPECT_EQ(p.frames_with_pixels(), 1);
  EXPECT_EQ(p.pixels(), 4);  // The ground pixel is not the branch's.
  EXPECT_NEAR(p.mean_mu_hat(), (0.10 + 0.15 + 0.05 + 0.90) / 4, 1e-6);
  // DOUBLE_EQ holds on every CPU: a share of 2 pixels in 4, one exact division.
  EXPECT_DOUBLE_EQ(p.share_below_obstacle_mu(), 0.5);  // 0.10 and 0.05; 0.15 is not below.
}

TEST(ObstaclePrediction, AccumulatesOverFramesAndCountsFramesWithoutTheObstacle) {
  ObstaclePrediction p(kBranch, 20.0);
  p.Add(RowFrame({kBranch, -1}, {1000, 1000}), std::vector<float>{0.0f, 1.0f});
  p.Add(RowFrame({-1, 3}, {1000, 1000}), std::vector<float>{1.0f, 1.0f});
  p.Add(RowFrame({kBranch, kBranch}, {1000, 1000}), std::vector<float>{1.0f, 0.5f});
  EXPECT_EQ(p.frames(), 3);
  EXPECT_EQ(p.frames_with_pixels(), 2);
  EXPECT_EQ(p.pixels(), 3);
  EXPECT_NEAR(p.mean_mu_hat(), 0.5, 1e-6);
  EXPECT_NEAR(p.share_below_obstacle_mu(), 1.0 / 3, 1e-9);
}

TEST(ObstaclePrediction, ConsidersOnlyTheMaskedPixelsGivenAMask) {
  ObstaclePrediction p(kBranch, 20.0);
  cv::Mat mask = (cv::Mat_<uint8_t>(1, 3) << 255, 0, 255);
  p.Add(RowFrame({kBranch, kBranch, -1}, {1000, 1000, 1000}), std::vector<float>{0.2f, 0.0f, 0.0f},
        mask);
  EXPECT_EQ(p.pixels(), 1);
  EXPECT_NEAR(p.mean_mu_hat(), 0.2, 1e-6);
  EXPECT_EQ(p.share_below_obstacle_mu(), 0.0);
}

// Frames in which no pixel counts: the frame is counted, the mean and share are NaN.
struct NoPixelCase {
  std::string name;
  std::vector<int> obstacle, depth_mm;
  std::vector<float> mu_hat;
  std::vector<uint8_t> mask;  // Empty: no mask.
};

class ObstaclePredictionWithoutPixels : public testing::TestWithParam<NoPixelCase> {};

TEST_P(ObstaclePredictionWithoutPixels, CountsTheFrameButNoPixelAndReportsNaN) {
  const NoPixelCase& c = GetParam();
  ObstaclePrediction p(kBranch, 20.0);
  cv::Mat mask;
  if (!c.mask.empty()) mask = cv::Mat(c.mask, true).reshape(1, 1);
  p.Add(RowFrame(c.obstacle, c.depth_mm), c.mu_hat, mask);
  EXPECT_EQ(p.frames(), 1);
  EXPECT_EQ(p.frames_with_pixels(), 0);
  EXPECT_EQ(p.pixels(), 0);
  EXPECT_TRUE(std::isnan(p.mean_mu_hat()));
  EXPECT_TRUE(std::isnan(p.share_below_obstacle_mu()));
}

INSTANTIATE_TEST_SUITE_P(
    EdgeCases, ObstaclePredictionWithoutPixels,
    testing::Values(NoPixelCase{"OnlyGround", {-1, -1}, {1000, 2000}, {0.1f, 0.1f}, {}},
                    NoPixelCase{"OnlyAnotherObstacle", {3, 3}, {1000, 2000}, {0.1f, 0.1f}, {}},
                    NoPixelCase{"NoDepthReturn", {kBranch, kBranch}, {0, 0}, {0.1f, 0.1f}, {}},
                    NoPixelCase{"BeyondMaxDepth", {kBranch}, {20001}, {0.1f}, {}},
                    NoPixelCase{"NoPrediction", {kBranch}, {1000}, {kNaN}, {}},
                    NoPixelCase{
                        "MaskedOut", {kBranch, kBranch}, {1000, 1000}, {0.1f, 0.1f}, {0, 0}}),
    [](const testing::TestParamInfo<NoPixelCase>& info) { return info.param.name; });

}  // namespace
}  // namespace fedec::nav
