#include "tools/sim/obstacle.h"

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
  static const char* kNames[] = {"tree_trunk",   "bush",       "wall",       "light_pole",
                                 "fire_hydrant", "parked_car", "low_branch", "bench"};
  return kNames[static_cast<int>(kind)];
}

float Obstacle::BoundRadius() const {
  switch (shape) {
    case Shape::kCylinder:
      return radius;
    case Shape::kBox:
      return std::hypot(half_x, half_y);
    case Shape::kEllipsoid:
      return std::max(half_x, half_y);
    case Shape::kBar:
      return half_length + (z_max - z_min) / 2;
  }
  return radius;
}

namespace {

// Each shape's intersection in the obstacle's yawed frame (origin o, direction d, both
// relative to the obstacle's (x, y)): the distance and the local outward normal.
struct LocalHit {
  float t;
  cv::Vec3f normal;
};

std::optional<LocalHit> HitCylinder(const Obstacle& b, const cv::Vec3f& o, const cv::Vec3f& d) {
  std::optional<float> t = SmallestRoot(d[0] * d[0] + d[1] * d[1], 2 * (o[0] * d[0] + o[1] * d[1]),
                                        o[0] * o[0] + o[1] * o[1] - b.radius * b.radius);
  if (t) {
    const float z = o[2] + *t * d[2];
    if (z >= b.z_min && z <= b.z_max) {
      return LocalHit{*t, cv::Vec3f(o[0] + *t * d[0], o[1] + *t * d[1], 0) * (1.0f / b.radius)};
    }
  }
  if (d[2] < 0 && o[2] > b.z_max) {  // The top cap, seen from above.
    const float tc = (b.z_max - o[2]) / d[2];
    const float px = o[0] + tc * d[0], py = o[1] + tc * d[1];
    if (px * px + py * py <= b.radius * b.radius) return LocalHit{tc, cv::Vec3f(0, 0, 1)};
  }
  return std::nullopt;
}

std::optional<LocalHit> HitBox(const Obstacle& b, const cv::Vec3f& o, const cv::Vec3f& d) {
  const float lo[3] = {-b.half_x, -b.half_y, b.z_min}, hi[3] = {b.half_x, b.half_y, b.z_max};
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
  cv::Vec3f n(0, 0, 0);
  n[axis] = sign;
  return LocalHit{t_near, n};
}

std::optional<LocalHit> HitEllipsoid(const Obstacle& b, const cv::Vec3f& o, const cv::Vec3f& d) {
  const float rz = (b.z_max - b.z_min) / 2, zc = (b.z_max + b.z_min) / 2;
  const cv::Vec3f os(o[0] / b.half_x, o[1] / b.half_y, (o[2] - zc) / rz);
  const cv::Vec3f ds(d[0] / b.half_x, d[1] / b.half_y, d[2] / rz);
  std::optional<float> t = SmallestRoot(ds.dot(ds), 2 * os.dot(ds), os.dot(os) - 1);
  if (!t) return std::nullopt;
  const cv::Vec3f p = os + *t * ds;
  return LocalHit{*t, cv::normalize(cv::Vec3f(p[0] / b.half_x, p[1] / b.half_y, p[2] / rz))};
}

std::optional<LocalHit> HitBar(const Obstacle& b, const cv::Vec3f& o, const cv::Vec3f& d) {
  const float r = (b.z_max - b.z_min) / 2, oz = o[2] - (b.z_max + b.z_min) / 2;
  std::optional<float> t = SmallestRoot(d[1] * d[1] + d[2] * d[2], 2 * (o[1] * d[1] + oz * d[2]),
                                        o[1] * o[1] + oz * oz - r * r);
  if (!t || std::abs(o[0] + *t * d[0]) > b.half_length) return std::nullopt;
  return LocalHit{*t, cv::Vec3f(0, o[1] + *t * d[1], oz + *t * d[2]) * (1.0f / r)};
}

}  // namespace

std::optional<RayHit> Obstacle::Intersect(const cv::Vec3f& origin, const cv::Vec3f& dir,
                                          float max_t) const {
  // A vertical cylinder looks the same at every yaw: skip the trigonometry.
  const bool round = shape == Shape::kCylinder;
  const float c = round ? 1.0f : std::cos(yaw), s = round ? 0.0f : std::sin(yaw);
  const float dx = origin[0] - x, dy = origin[1] - y;
  const cv::Vec3f o(c * dx + s * dy, -s * dx + c * dy, origin[2]);
  const cv::Vec3f d(c * dir[0] + s * dir[1], -s * dir[0] + c * dir[1], dir[2]);
  std::optional<LocalHit> hit;
  switch (shape) {
    case Shape::kCylinder:
      hit = HitCylinder(*this, o, d);
      break;
    case Shape::kBox:
      hit = HitBox(*this, o, d);
      break;
    case Shape::kEllipsoid:
      hit = HitEllipsoid(*this, o, d);
      break;
    case Shape::kBar:
      hit = HitBar(*this, o, d);
      break;
  }
  if (!hit || hit->t >= max_t) return std::nullopt;
  const cv::Vec3f& n = hit->normal;  // Back to the world frame.
  return RayHit{hit->t, cv::Vec3f(c * n[0] - s * n[1], s * n[0] + c * n[1], n[2])};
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
    case Shape::kCylinder:
      return lx * lx + ly * ly <= (radius + margin) * (radius + margin);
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
