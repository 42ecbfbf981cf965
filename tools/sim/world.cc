#include "tools/sim/world.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::sim {

World::World(std::string environment, float half_size_m, float cell_m, uint64_t texture_seed)
    : environment_(std::move(environment)),
      half_size_m_(half_size_m),
      cell_m_(cell_m),
      cells_(static_cast<int>(std::ceil(2 * half_size_m / cell_m))),
      texture_seed_(texture_seed),
      map_(static_cast<size_t>(cells_) * cells_, 0) {
  CHECK_GT(half_size_m, 0.0f);
  CHECK_GT(cell_m, 0.0f);
}

TerrainId World::TerrainAt(float x, float y) const {
  int ix = static_cast<int>(std::floor((x + half_size_m_) / cell_m_));
  int iy = static_cast<int>(std::floor((y + half_size_m_) / cell_m_));
  ix = std::clamp(ix, 0, cells_ - 1);
  iy = std::clamp(iy, 0, cells_ - 1);
  return Cell(ix, iy);
}

namespace {

Hit GroundOrNothing(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t) {
  Hit hit;
  hit.t = max_t;
  if (dir[2] < -1e-6f && origin[2] > 0) {
    const float t = -origin[2] / dir[2];
    if (t < hit.t) {
      hit.kind = Hit::Kind::kGround;
      hit.t = t;
    }
  }
  return hit;
}

bool TestObstacle(const std::vector<Obstacle>& obstacles, int i, const cv::Vec3f& origin,
                  const cv::Vec3f& dir, Hit* hit) {
  if (auto h = obstacles[i].Intersect(origin, dir, hit->t)) {
    hit->kind = Hit::Kind::kObstacle;
    hit->t = h->t;
    hit->obstacle = i;
    hit->normal = h->normal;
    return true;
  }
  return false;
}

}  // namespace

Hit World::CastRay(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t,
                   std::span<const int> candidates) const {
  Hit hit = GroundOrNothing(origin, dir, max_t);
  if (candidates.empty()) {
    for (int i = 0; i < static_cast<int>(obstacles_.size()); ++i) {
      TestObstacle(obstacles_, i, origin, dir, &hit);
    }
  } else {
    for (int i : candidates) TestObstacle(obstacles_, i, origin, dir, &hit);
  }
  Finish(origin, dir, &hit);
  return hit;
}

Hit World::CastRaySorted(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t,
                         std::span<const RayCandidate> candidates) const {
  Hit hit = GroundOrNothing(origin, dir, max_t);
  const float horizontal = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1]);
  for (const RayCandidate& c : candidates) {
    // A unit ray covers `horizontal` metres sideways per metre: it cannot reach this
    // obstacle (or any later one) before t = near_m / horizontal.
    if (c.near_m > hit.t * horizontal) break;
    TestObstacle(obstacles_, c.obstacle, origin, dir, &hit);
  }
  Finish(origin, dir, &hit);
  return hit;
}

void World::Finish(const cv::Vec3f& origin, const cv::Vec3f& dir, Hit* out) const {
  Hit& hit = *out;
  hit.point = origin + hit.t * dir;
  if (hit.kind == Hit::Kind::kGround) {
    hit.point[2] = 0;
    hit.normal = cv::Vec3f(0, 0, 1);
    hit.terrain = TerrainAt(hit.point[0], hit.point[1]);
  }
}

int World::TouchedObstacle(float x, float y, float radius, float height) const {
  for (int i = 0; i < static_cast<int>(obstacles_.size()); ++i) {
    if (obstacles_[i].TouchesBody(x, y, radius, height)) return i;
  }
  return -1;
}

bool World::Inside(float x, float y, float margin) const {
  return std::abs(x) <= half_size_m_ - margin && std::abs(y) <= half_size_m_ - margin;
}

}  // namespace fedec::sim
