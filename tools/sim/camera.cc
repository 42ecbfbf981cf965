#include "tools/sim/camera.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::sim {

Camera::Camera(const CameraSpec& spec) : spec_(spec) {
  CHECK_GT(spec.width, 0);
  CHECK_GT(spec.height, 0);
  CHECK(spec.hfov_deg > 1.0f && spec.hfov_deg < 179.0f);
  const float kDeg = static_cast<float>(CV_PI / 180.0);
  focal_px_ = 0.5f * spec.width / std::tan(0.5f * spec.hfov_deg * kDeg);
  const float p = spec.pitch_deg * kDeg;
  const cv::Vec3f forward(std::cos(p), 0, -std::sin(p));
  const cv::Vec3f down(-std::sin(p), 0, -std::cos(p));
  const cv::Vec3f right(0, -1, 0);
  const float cx = 0.5f * spec.width, cy = 0.5f * spec.height;
  rays_robot_.resize(static_cast<size_t>(spec.width) * spec.height);
  axial_.resize(rays_robot_.size());
  az_min_.assign(spec.width, 1e9f);
  az_max_.assign(spec.width, -1e9f);
  for (int r = 0; r < spec.height; ++r) {
    for (int c = 0; c < spec.width; ++c) {
      const float xc = (c + 0.5f - cx) / focal_px_, yc = (r + 0.5f - cy) / focal_px_;
      const cv::Vec3f d = cv::normalize(forward + xc * right + yc * down);
      const size_t i = static_cast<size_t>(r) * spec.width + c;
      rays_robot_[i] = d;
      axial_[i] = d.dot(forward);
      const float az = std::atan2(d[1], d[0]);
      az_min_[c] = std::min(az_min_[c], az);
      az_max_[c] = std::max(az_max_[c], az);
    }
  }
}

cv::Vec3f Camera::Origin(const Pose2D& pose) const {
  return {pose.x + spec_.forward_offset_m * std::cos(pose.yaw),
          pose.y + spec_.forward_offset_m * std::sin(pose.yaw), spec_.height_m};
}

cv::Vec3f Camera::Ray(const Pose2D& pose, int row, int col) const {
  const cv::Vec3f& d = rays_robot_[static_cast<size_t>(row) * spec_.width + col];
  const float c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]};
}

}  // namespace fedec::sim
