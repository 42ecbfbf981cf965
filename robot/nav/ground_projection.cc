#include "robot/nav/ground_projection.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/base/check.h"

namespace fedec::robot::nav {

PinholeCamera PinholeCamera::FromHorizontalFov(int width, int height, double hfov_rad) {
  CHECK_GT(width, 0);
  CHECK_GT(height, 0);
  CHECK(hfov_rad > 0 && hfov_rad < 3.14159) << hfov_rad;
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  c.fy = c.fx;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

Eigen::Vector3d BackProject(const PinholeCamera& camera, const CameraMount& mount,
                            const State& robot, double u, double v, double depth_m) {
  const double xc = (u - camera.cx) / camera.fx * depth_m;  // Right.
  const double yc = (v - camera.cy) / camera.fy * depth_m;  // Down.
  const double zc = depth_m;                                // Forward.
  const double cp = std::cos(mount.pitch_down_rad), sp = std::sin(mount.pitch_down_rad);
  // Camera axes in the body frame (x forward, y left, z up).
  const Eigen::Vector3d right(0, -1, 0);
  const Eigen::Vector3d down(-sp, 0, -cp);
  const Eigen::Vector3d forward(cp, 0, -sp);
  const Eigen::Vector3d body = Eigen::Vector3d(mount.forward_m, mount.left_m, mount.height_m) +
                               xc * right + yc * down + zc * forward;
  const double ch = std::cos(robot.heading_rad), sh = std::sin(robot.heading_rad);
  return {robot.x_m + ch * body.x() - sh * body.y(), robot.y_m + sh * body.x() + ch * body.y(),
          body.z()};
}

ProjectionStats ProjectToGround(std::span<const float> traversability,
                                std::span<const float> depth_m, const PinholeCamera& camera,
                                const CameraMount& mount, const State& robot,
                                const ProjectionOptions& options, TraversabilityMap* map) {
  CHECK(map != nullptr);
  const size_t pixels = static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  CHECK_EQ(traversability.size(), pixels);
  CHECK_EQ(depth_m.size(), pixels);
  const GridSpec& spec = map->spec();
  const size_t cells = static_cast<size_t>(spec.cols) * spec.rows;
  std::vector<double> ground_sum(cells, 0.0);
  std::vector<int> ground_count(cells, 0);
  std::vector<double> elevated_min(cells, 2.0);  // > 1: none.
  ProjectionStats stats;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const size_t i = static_cast<size_t>(v) * camera.width + u;
      const double d = depth_m[i];
      const double mu = traversability[i];
      int col = 0, row = 0;
      if (!std::isfinite(d) || d < options.min_depth_m || d > options.max_depth_m ||
          !std::isfinite(mu)) {
        ++stats.pixels_skipped;
        continue;
      }
      const Eigen::Vector3d p = BackProject(camera, mount, robot, u, v, d);
      if (p.z() > options.max_point_height_m || !map->CellOf(p.x(), p.y(), &col, &row)) {
        ++stats.pixels_skipped;
        continue;
      }
      const size_t cell = static_cast<size_t>(row) * spec.cols + col;
      if (p.z() > options.ground_height_m) {
        elevated_min[cell] = std::min(elevated_min[cell], mu);
        ++stats.elevated_pixels;
      } else {
        ground_sum[cell] += mu;
        ++ground_count[cell];
      }
      ++stats.pixels_used;
    }
  }
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      const size_t cell = static_cast<size_t>(row) * spec.cols + col;
      const bool elevated = elevated_min[cell] <= 1.0;
      if (ground_count[cell] == 0 && !elevated) continue;
      double value = ground_count[cell] ? ground_sum[cell] / ground_count[cell] : 1.0;
      if (elevated) value = std::min(value, elevated_min[cell]);
      if (map->elevated(col, row)) value = std::min(value, map->cell(col, row));
      map->SetCell(col, row, value);
      if (elevated) map->MarkElevated(col, row);
      ++stats.cells_updated;
    }
  }
  return stats;
}

}  // namespace fedec::robot::nav
