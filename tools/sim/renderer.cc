#include "tools/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tools/sim/angles.h"
#include "tools/sim/noise.h"

namespace fedec::sim {
namespace {

float WrapAngle(float a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// For each image column, the obstacles whose bounding cylinder its rays can meet.
std::vector<std::vector<RayCandidate>> CullPerColumn(const World& world, const Camera& camera,
                                                     const Pose2D& pose) {
  const int width = camera.spec().width;
  std::vector<std::vector<RayCandidate>> columns(width);
  const cv::Vec3f origin = camera.Origin(pose);
  const auto& obstacles = world.obstacles();
  for (int i = 0; i < static_cast<int>(obstacles.size()); ++i) {
    const Obstacle& o = obstacles[i];
    const float dx = o.x - origin[0], dy = o.y - origin[1];
    const float dist = std::sqrt(dx * dx + dy * dy), r = o.BoundRadius();
    if (dist - r > kRenderRangeM) continue;
    float lo = -10, hi = 10;  // The camera is inside the bound: every column.
    if (dist > r) {
      const float centre = WrapAngle(std::atan2(dy, dx) - pose.yaw);
      const float half = std::asin(r / dist);
      lo = centre - half;
      hi = centre + half;
    }
    for (int c = 0; c < width; ++c) {
      if (hi >= camera.ColumnAzimuthMin(c) && lo <= camera.ColumnAzimuthMax(c)) {
        columns[c].push_back({i, std::max(0.0f, dist - r)});
      }
    }
  }
  for (auto& list : columns) {
    std::sort(list.begin(), list.end(), [](const RayCandidate& a, const RayCandidate& b) {
      return a.near_m < b.near_m || (a.near_m == b.near_m && a.obstacle < b.obstacle);
    });
  }
  return columns;
}

cv::Vec3f SkyColor(const World& world, const cv::Vec3f& dir) {
  const Lighting& light = world.lighting();
  const float up = std::max(dir[2], 0.0f);
  if (light.sky == SkyKind::kCanopy) {
    // Leaves with gaps of bright sky, fixed to the direction so they stay put.
    const float az = std::atan2(dir[1], dir[0]);
    const float leaves = FractalNoise(az * 6.0f, up * 10.0f, 3, world.texture_seed() + 77);
    const cv::Vec3f leaf(0.07f, 0.22f, 0.11f), gap(0.85f, 0.88f, 0.86f);
    return leaves > 0.68f ? gap : leaf * (0.6f + leaves);
  }
  const cv::Vec3f horizon(0.86f, 0.82f, 0.78f), zenith(0.88f, 0.62f, 0.38f);
  const float k = std::sqrt(up);
  return horizon * (1 - k) + zenith * k;
}

cv::Vec3f ShadeHit(const World& world, const Hit& hit) {
  const Lighting& light = world.lighting();
  cv::Vec3f albedo;
  if (hit.kind == Hit::Kind::kGround) {
    const float detail = std::clamp(1.0f - hit.t / 10.0f, 0.0f, 1.0f);
    albedo = TerrainAlbedo(hit.terrain, hit.point[0], hit.point[1], detail, world.texture_seed());
  } else {
    const Obstacle& o = world.obstacles()[hit.obstacle];
    const float grain = o.kind == ObstacleKind::kBush ? 0.5f : 0.18f;
    const float n = ValueNoise(hit.point[0] * 9.0f + hit.point[2] * 7.0f,
                               hit.point[1] * 9.0f - hit.point[2] * 5.0f,
                               world.texture_seed() + static_cast<uint64_t>(hit.obstacle));
    albedo = o.albedo * (1.0f + grain * (n - 0.5f));
  }
  const float sun = std::max(0.0f, hit.normal.dot(light.SunDirection()));
  float lit = light.ambient + (1.0f - light.ambient) * sun;
  if (light.canopy_shade > 0) {
    const float dapple =
        FractalNoise(hit.point[0] * 0.4f, hit.point[1] * 0.4f, 2, world.texture_seed() + 3);
    lit *= 1.0f - light.canopy_shade * (dapple > 0.5f ? 0.2f : 1.0f);
  }
  return albedo * lit;
}

}  // namespace

Frame Render(const World& world, const Camera& camera, const Pose2D& pose, Rng& rng) {
  const CameraSpec& spec = camera.spec();
  Frame f;
  f.color.create(spec.height, spec.width, CV_8UC3);
  f.depth.create(spec.height, spec.width, CV_16UC1);
  f.hit_kind.create(spec.height, spec.width, CV_8UC1);
  f.obstacle.create(spec.height, spec.width, CV_32SC1);
  f.point.create(spec.height, spec.width, CV_32FC3);
  const std::vector<std::vector<RayCandidate>> columns = CullPerColumn(world, camera, pose);
  const cv::Vec3f origin = camera.Origin(pose);
  const Lighting& light = world.lighting();
  const cv::Vec3f gain = light.Tint() * light.brightness;
  for (int r = 0; r < spec.height; ++r) {
    for (int c = 0; c < spec.width; ++c) {
      const cv::Vec3f dir = camera.Ray(pose, r, c);
      const Hit hit = world.CastRaySorted(origin, dir, kRenderRangeM, columns[c]);
      cv::Vec3f rgb;
      float depth_m = 0;
      if (hit.kind == Hit::Kind::kSky) {
        rgb = SkyColor(world, dir);
      } else {
        const float haze = 1.0f - std::exp(-hit.t / 40.0f);
        rgb = ShadeHit(world, hit) * (1 - haze) + cv::Vec3f(0.8f, 0.78f, 0.75f) * haze;
        depth_m = camera.AxialDepth(r, c, hit.t);
      }
      cv::Vec3b& px = f.color.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        const float v = rgb[k] * gain[k] + static_cast<float>(0.012 * rng.Triangular());
        px[k] = static_cast<uint8_t>(std::clamp(v * 255.0f + 0.5f, 0.0f, 255.0f));
      }
      if (depth_m > 0) {
        depth_m +=
            static_cast<float>(spec.depth_noise_per_m2 * rng.Triangular()) * depth_m * depth_m;
      }
      const bool no_return =
          depth_m <= 0 || depth_m > spec.max_range_m || rng.Bernoulli(spec.dropout);
      f.depth.at<uint16_t>(r, c) =
          no_return ? 0 : static_cast<uint16_t>(std::min(depth_m * 1000.0f + 0.5f, 65535.0f));
      f.hit_kind.at<uint8_t>(r, c) = static_cast<uint8_t>(hit.kind);
      f.obstacle.at<int32_t>(r, c) = hit.obstacle;
      f.point.at<cv::Vec3f>(r, c) = hit.point;
    }
  }
  return f;
}

}  // namespace fedec::sim
