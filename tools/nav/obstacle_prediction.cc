#include "tools/nav/obstacle_prediction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/check.h"

namespace fedec::nav {

void ObstaclePrediction::Add(const sim::Frame& frame, std::span<const float> predicted,
                             const cv::Mat& mask) {
  const int h = frame.depth.rows, w = frame.depth.cols;
  CHECK_EQ(predicted.size(), static_cast<size_t>(h) * w);
  CHECK(frame.obstacle.type() == CV_32SC1 && frame.obstacle.size() == frame.depth.size());
  CHECK(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == frame.depth.size()));
  const auto max_mm = static_cast<uint16_t>(std::clamp(max_depth_m_ * 1000, 0.0, 65535.0));
  int64_t in_frame = 0;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const float p = predicted[static_cast<size_t>(r) * w + c];
      const uint16_t d = frame.depth.at<uint16_t>(r, c);
      if (frame.obstacle.at<int32_t>(r, c) != obstacle_ || d == 0 || d > max_mm ||
          !std::isfinite(p) || (!mask.empty() && mask.at<uint8_t>(r, c) == 0)) {
        continue;
      }
      ++in_frame;
      sum_ += p;
      below_ += p < obstacle_mu_;
    }
  }
  ++frames_;
  frames_with_pixels_ += in_frame > 0;
  pixels_ += in_frame;
}

double ObstaclePrediction::mean_mu_hat() const {
  return pixels_ ? sum_ / static_cast<double>(pixels_) : std::numeric_limits<double>::quiet_NaN();
}

double ObstaclePrediction::share_below_obstacle_mu() const {
  return pixels_ ? static_cast<double>(below_) / static_cast<double>(pixels_)
                 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace fedec::nav
