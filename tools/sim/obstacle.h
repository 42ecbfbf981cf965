// Obstacle: one solid primitive of the synthetic world, with the two queries the world
// needs: where a camera ray first hits it, and whether the robot's body touches it.
//
// Shapes (positions in metres, world frame: x east, y north, z up; yaw about z):
//   kCylinder   vertical, axis through (x, y), radius, from z_min to z_max (tree trunks,
//               light poles, fire hydrants)
//   kBox        centred on (x, y), half extents half_x, half_y in its yawed frame, from
//               z_min to z_max (walls, parked cars, benches)
//   kEllipsoid  centred on (x, y, (z_min + z_max) / 2), radii half_x, half_y,
//               (z_max - z_min) / 2 in its yawed frame (bushes)
//   kBar        horizontal cylinder along the yawed x axis, half_length long each way,
//               axis height (z_min + z_max) / 2, radius (z_max - z_min) / 2 (low
//               branches: they stop the robot, but the ground under them stays ground)
//
// Thread-safety: a value; const methods are pure.
#ifndef FEDEC_TOOLS_SIM_OBSTACLE_H_
#define FEDEC_TOOLS_SIM_OBSTACLE_H_

#include <cstdint>
#include <optional>

#include "opencv2/core.hpp"

namespace fedec::sim {

enum class ObstacleKind : uint8_t {
  kTreeTrunk,
  kBush,
  kWall,
  kLightPole,
  kFireHydrant,
  kParkedCar,
  kLowBranch,
  kBench,
};
const char* ObstacleKindName(ObstacleKind kind);

enum class Shape : uint8_t { kCylinder, kBox, kEllipsoid, kBar };

struct RayHit {
  float t;           // Distance along the (unit) ray.
  cv::Vec3f normal;  // Outward unit normal at the hit, world frame.
};

struct Obstacle {
  ObstacleKind kind = ObstacleKind::kTreeTrunk;
  Shape shape = Shape::kCylinder;
  cv::Vec3f albedo{0.5f, 0.5f, 0.5f};  // B, G, R in [0, 1].
  float x = 0, y = 0;
  float z_min = 0, z_max = 1;
  float radius = 0.2f;
  float half_x = 0.5f, half_y = 0.5f;
  float half_length = 1.0f;
  float yaw = 0;

  // The radius of a vertical cylinder about (x, y) that contains the obstacle.
  float BoundRadius() const;
  // The first hit of the ray origin + t * dir, 0 < t < max_t. REQUIRES: |dir| = 1.
  std::optional<RayHit> Intersect(const cv::Vec3f& origin, const cv::Vec3f& dir, float max_t) const;
  // True if a robot body (a disc of `radius` about (x, y), from the ground up to
  // `height`) overlaps the obstacle.
  bool TouchesBody(float x, float y, float radius, float height) const;
  // True if the ground point (x, y) lies under the obstacle's footprint grown by
  // `margin` (used to paint the face the robot runs into).
  bool CoversGround(float x, float y, float margin) const;
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_OBSTACLE_H_
