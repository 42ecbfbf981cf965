#include "tools/nav/prediction_audit.h"

#include <cmath>

#include "common/base/check.h"
#include "tools/sim/world.h"

namespace fedec::nav {

void PredictionAudit::Add(const sim::Frame& frame, std::span<const float> predicted,
                          std::span<const float> oracle) {
  const int h = frame.depth.rows, w = frame.depth.cols;
  CHECK_EQ(predicted.size(), static_cast<size_t>(h) * w);
  CHECK_EQ(oracle.size(), predicted.size());
  const auto max_mm = static_cast<uint16_t>(std::min(65535.0, max_depth_m_ * 1000));
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const uint16_t d = frame.depth.at<uint16_t>(r, c);
      const size_t i = static_cast<size_t>(r) * w + c;
      if (d == 0 || d > max_mm || !std::isfinite(oracle[i]) || !std::isfinite(predicted[i])) {
        continue;
      }
      const auto kind = static_cast<sim::Hit::Kind>(frame.hit_kind.at<uint8_t>(r, c));
      if (kind == sim::Hit::Kind::kGround) {
        ++ground_;
        ground_abs_ += std::abs(predicted[i] - oracle[i]);
        ground_signed_ += predicted[i] - oracle[i];
      } else if (kind == sim::Hit::Kind::kObstacle &&
                 frame.point.at<cv::Vec3f>(r, c)[2] <= max_point_height_m_) {
        ++obstacle_;
        obstacle_sum_ += predicted[i];
        obstacle_below_ += predicted[i] < obstacle_mu_;
      }
    }
  }
}

}  // namespace fedec::nav
