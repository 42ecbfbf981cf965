#include "tools/nav/oracle_traversability.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "common/base/check.h"
#include "tools/sim/terrain.h"

namespace fedec::nav {

std::vector<float> OracleTraversability(const sim::World& world, const sim::Frame& frame) {
  const int h = frame.hit_kind.rows, w = frame.hit_kind.cols;
  std::vector<float> mu(static_cast<size_t>(h) * w, std::numeric_limits<float>::quiet_NaN());
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const auto kind = static_cast<sim::Hit::Kind>(frame.hit_kind.at<uint8_t>(r, c));
      float& out = mu[static_cast<size_t>(r) * w + c];
      if (kind == sim::Hit::Kind::kObstacle) {
        out = 0.0f;
      } else if (kind == sim::Hit::Kind::kGround) {
        const cv::Vec3f& p = frame.point.at<cv::Vec3f>(r, c);
        out = sim::Terrain(world.TerrainAt(p[0], p[1])).mu;
      }
    }
  }
  return mu;
}

std::vector<float> DepthMetres(const sim::Frame& frame) {
  CHECK_EQ(frame.depth.type(), CV_16UC1);
  std::vector<float> depth(static_cast<size_t>(frame.depth.rows) * frame.depth.cols);
  for (int r = 0; r < frame.depth.rows; ++r) {
    for (int c = 0; c < frame.depth.cols; ++c) {
      depth[static_cast<size_t>(r) * frame.depth.cols + c] = frame.depth.at<uint16_t>(r, c) * 1e-3f;
    }
  }
  return depth;
}

robot::nav::PinholeCamera CameraOf(const sim::Camera& camera) {
  robot::nav::PinholeCamera p;
  p.width = camera.spec().width;
  p.height = camera.spec().height;
  p.fx = p.fy = camera.focal_px();
  p.cx = 0.5 * (p.width - 1);
  p.cy = 0.5 * (p.height - 1);
  return p;
}

robot::nav::CameraMount MountOf(const sim::CameraSpec& spec) {
  robot::nav::CameraMount m;
  m.forward_m = spec.forward_offset_m;
  m.height_m = spec.height_m;
  m.pitch_down_rad = spec.pitch_deg * std::numbers::pi / 180;
  return m;
}

}  // namespace fedec::nav
