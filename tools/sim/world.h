// World: one synthetic place a robot drives in: a square terrain map (a grid of terrain
// types), a list of obstacles, the lighting, and the queries the renderer, the robot and
// the tests share: the terrain under a point, the first thing a ray hits, and the first
// obstacle the robot's body touches.
//
// Coordinates are metres, x east, y north, z up, origin at the map centre; the map spans
// [-half_size_m, half_size_m] on both axes. Outside it the terrain of the border cell
// continues.
//
// Thread-safety: const methods are safe from several threads once the world is built.
#ifndef FEDEC_TOOLS_SIM_WORLD_H_
#define FEDEC_TOOLS_SIM_WORLD_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tools/sim/lighting.h"
#include "tools/sim/obstacle.h"
#include "tools/sim/terrain.h"

namespace fedec::sim {

struct Hit {
  enum class Kind { kSky, kGround, kObstacle };
  Kind kind = Kind::kSky;
  float t = 0;                            // Distance along the ray.
  int obstacle = -1;                      // Index into obstacles() for kObstacle.
  cv::Vec3f point;                        // World point hit.
  cv::Vec3f normal;                       // Unit normal (ground: +z).
  TerrainId terrain = TerrainId::kGrass;  // The terrain under `point` (ground hits).
};

// An obstacle worth testing for one ray, with a lower bound of how far (horizontally)
// from the ray's origin it starts. Sorted by near_m, a caster can stop early.
struct RayCandidate {
  int obstacle;
  float near_m;
};

class World {
 public:
  // REQUIRES: half_size_m > 0, cell_m > 0.
  World(std::string environment, float half_size_m, float cell_m, uint64_t texture_seed);

  const std::string& environment() const { return environment_; }
  float half_size_m() const { return half_size_m_; }
  float cell_m() const { return cell_m_; }
  int cells() const { return cells_; }
  uint64_t texture_seed() const { return texture_seed_; }

  // Terrain map.
  TerrainId TerrainAt(float x, float y) const;
  void SetCell(int ix, int iy, TerrainId id) {
    map_[static_cast<size_t>(iy) * cells_ + ix] = static_cast<uint8_t>(id);
  }
  TerrainId Cell(int ix, int iy) const {
    return static_cast<TerrainId>(map_[static_cast<size_t>(iy) * cells_ + ix]);
  }
  // The world x (or y) of the centre of cell column (row) i.
  float CellCentre(int i) const { return -half_size_m_ + (i + 0.5f) * cell_m_; }

  std::vector<Obstacle>& obstacles() { return obstacles_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  Lighting& lighting() { return lighting_; }
  const Lighting& lighting() const { return lighting_; }

  // The first hit of origin + t * dir, t < max_t, against the ground plane z = 0 and the
  // obstacles listed in `candidates` (all obstacles when empty). REQUIRES: |dir| = 1.
  Hit CastRay(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t,
              std::span<const int> candidates = {}) const;
  // The same against `candidates` sorted by near_m (the renderer's culled lists): stops
  // at the first candidate that cannot be nearer than the best hit so far.
  Hit CastRaySorted(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t,
                    std::span<const RayCandidate> candidates) const;
  // The index of the first obstacle the robot body (disc of `radius` at (x, y), `height`
  // tall) touches, or -1.
  int TouchedObstacle(float x, float y, float radius, float height) const;
  // True if (x, y) is inside the map with `margin` to spare.
  bool Inside(float x, float y, float margin) const;

 private:
  // Fills in the point, normal and terrain of a hit whose kind and t are known.
  void Finish(const cv::Vec3f& origin, const cv::Vec3f& dir, Hit* hit) const;

  std::string environment_;
  float half_size_m_;
  float cell_m_;
  int cells_;
  uint64_t texture_seed_;
  std::vector<uint8_t> map_;
  std::vector<Obstacle> obstacles_;
  Lighting lighting_;
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_WORLD_H_
