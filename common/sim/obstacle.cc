#include "common/sim/obstacle.h"

#include <algorithm>
#include <cmath>

namespace fedec::sim {
namespace {

constexpr float kEpsilon = 1e-4f;

// Smallest root of a t^2 + b t + c = 0 above kEpsilon, if any.
std::optional<float> SmallestRoot(float a, float b, float c) {
  if (std::abs(a) < 1e-12f) return std::nullopt;
  const float disc = b * b - 4 * a * c;
  if (disc < 0) return std::nullopt;
  const float sq = std::sqrt(disc);
  float t0 = (-b - sq) / (2 * a), t1 = (-b + sq) / (2 * a);
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > kEpsilon) return t0;
  if (t1 > kEpsilon) return t1;
  return std::nullopt;
}

}  // namespace

const char* ObstacleKindName(ObstacleKind kind) {
  static const char* kNames[] = {"tree_trunk", "bush",     "wall",       "light_pole",
                                 "fire_hydrant", "parked_car", "low_branch", "bench"};
  return kNames[static_cast<int>(kind)];
}

float Obstacle::BoundRadius() const {
  switch (shape) {
    case Shape::kCylinder: return radius;
    case Shape::kBox: return std::hypot(half_x, half_y);
    case Shape::kEllipsoid: return std::max(half_x, half_y);
    case Shape::kBar: return half_length + (z_max - z_min) / 2;
  }
  return radius;
}

std::optional<RayHit> Obstacle::Intersect(const cv::Vec3f& origin, const cv::Vec3f& dir,
                                          float max_t) const {
  // A vertical cylinder looks the same at every yaw: skip the trigonometry.
  const bool round = shape == Shape::kCylinder;
  const float c = round ? 1.0f : std::cos(yaw), s = round ? 0.0f : std::sin(yaw);
  const float dx = origin[0] - x, dy = origin[1] - y;
  // The ray in the obstacle's yawed frame.
  const cv::Vec3f o(c * dx + s * dy, -s * dx + c * dy, origin[2]);
  const cv::Vec3f d(c * dir[0] + s * dir[1], -s * dir[0] + c * dir[1], dir[2]);
  std::optional<float> t;
  cv::Vec3f n_local;
  switch (shape) {
    case Shape::kCylinder: {
      t = SmallestRoot(d[0] * d[0] + d[1] * d[1], 2 * (o[0] * d[0] + o[1] * d[1]),
                       o[0] * o[0] + o[1] * o[1] - radius * radius);
      if (t) {
        const float z = o[2] + *t * d[2];
        if (z < z_min || z > z_max) t.reset();
        n_local = cv::Vec3f(o[0] + *t * d[0], o[1] + *t * d[1], 0) * (1.0f / radius);
      }
      if (!t && d[2] < 0 && o[2] > z_max) {  // Top cap, seen from above.
        const float tc = (z_max - o[2]) / d[2];
        const float px = o[0] + tc * d[0], py = o[1] + tc * d[1];
        if (px * px + py * py <= radius * radius) {
          t = tc;
          n_local = cv::Vec3f(0, 0, 1);
        }
      }
      break;
    }
    case Shape::kBox: {
      const float lo[3] = {-half_x, -half_y, z_min}, hi[3] = {half_x, half_y, z_max};
      float t_near = -1e30f, t_far = 1e30f;
      int axis = 0;
      float sign = -1;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-9f) {
          if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
          continue;
        }
        float t0 = (lo[k] - o[k]) / d[k], t1 = (hi[k] - o[k]) / d[k];
        float enter_sign = -1;
        if (t0 > t1) {
          std::swap(t0, t1);
          enter_sign = 1;
        }
        if (t0 > t_near) {
          t_near = t0;
          axis = k;
          sign = enter_sign;
        }
        t_far = std::min(t_far, t1);
      }
      if (t_near > t_far || t_near <= kEpsilon) return std::nullopt;
      t = t_near;
      n_local = cv::Vec3f(0, 0, 0);
      n_local[axis] = sign;
      break;
    }
    case Shape::kEllipsoid: {
      const float rz = (z_max - z_min) / 2, zc = (z_max + z_min) / 2;
      const cv::Vec3f os(o[0] / half_x, o[1] / half_y, (o[2] - zc) / rz);
      const cv::Vec3f ds(d[0] / half_x, d[1] / half_y, d[2] / rz);
      t = SmallestRoot(ds.dot(ds), 2 * os.dot(ds), os.dot(os) - 1);
      if (t) {
        const cv::Vec3f p = os + *t * ds;
        n_local = cv::normalize(cv::Vec3f(p[0] / half_x, p[1] / half_y, p[2] / rz));
      }
      break;
    }
    case Shape::kBar: {
      const float r = (z_max - z_min) / 2, zc = (z_max + z_min) / 2;
      const float oz = o[2] - zc;
      t = SmallestRoot(d[1] * d[1] + d[2] * d[2], 2 * (o[1] * d[1] + oz * d[2]),
                       o[1] * o[1] + oz * oz - r * r);
      if (t && std::abs(o[0] + *t * d[0]) > half_length) t.reset();
      if (t) n_local = cv::Vec3f(0, o[1] + *t * d[1], oz + *t * d[2]) * (1.0f / r);
      break;
    }
  }
  if (!t || *t >= max_t) return std::nullopt;
  // Back to the world frame.
  const cv::Vec3f n(c * n_local[0] - s * n_local[1], s * n_local[0] + c * n_local[1],
                    n_local[2]);
  return RayHit{*t, n};
}

bool Obstacle::TouchesBody(float bx, float by, float body_radius, float height) const {
  if (z_min > height || z_max < 0) return false;
  const float dx = bx - x, dy = by - y;
  if (dx * dx + dy * dy > (BoundRadius() + body_radius) * (BoundRadius() + body_radius)) {
    return false;
  }
  return CoversGround(bx, by, body_radius);
}

bool Obstacle::CoversGround(float gx, float gy, float margin) const {
  const bool round = shape == Shape::kCylinder;
  const float c = round ? 1.0f : std::cos(yaw), s = round ? 0.0f : std::sin(yaw);
  const float dx = gx - x, dy = gy - y;
  const float lx = c * dx + s * dy, ly = -s * dx + c * dy;
  switch (shape) {
    case Shape::kCylinder: return lx * lx + ly * ly <= (radius + margin) * (radius + margin);
    case Shape::kBox: {
      const float qx = std::max(std::abs(lx) - half_x, 0.0f);
      const float qy = std::max(std::abs(ly) - half_y, 0.0f);
      return qx * qx + qy * qy <= margin * margin;
    }
    case Shape::kEllipsoid: {
      const float ax = half_x + margin, ay = half_y + margin;
      return (lx * lx) / (ax * ax) + (ly * ly) / (ay * ay) <= 1.0f;
    }
    case Shape::kBar: {
      const float r = (z_max - z_min) / 2;
      const float qx = std::max(std::abs(lx) - half_length, 0.0f);
      return qx * qx + ly * ly <= (r + margin) * (r + margin);
    }
  }
  return false;
}

}  // namespace fedec::sim
