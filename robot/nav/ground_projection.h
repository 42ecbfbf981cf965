// Ground projection: how a per-pixel traversability image (WayFAST's output) reaches the
// planner. Each pixel with a valid depth is back-projected through a pinhole camera into
// 3-D, carried into the world frame with the camera's pose on the robot and the robot's
// pose, dropped onto the ground plane (its height is discarded) and averaged into the grid
// cell under it.
//
// Frames. Camera (OpenCV): x right, y down, z forward along the optical axis; pixel (u, v)
// is column u, row v with integer coordinates at pixel centres, so the principal point of
// a W x H image without offset is ((W - 1) / 2, (H - 1) / 2). Depth is the z distance in
// metres (as a ZED or the synthetic renderer reports it, not the ray length). Robot body:
// x forward, y left, z up, origin on the ground under the robot's centre. The camera sits at
// `mount` on the body, pitched down by `pitch_down_rad`. World: the ENU frame of
// TraversabilityMap, the robot at (x, y) with heading psi.
//
// Fusion. Ground points (at most `ground_height_m` up) and elevated points (above that, up
// to `max_point_height_m`; higher ones are canopy the robot passes under and are skipped, as
// are depths outside [min_depth_m, max_depth_m]) are kept apart, because a thin obstacle
// (a low branch, a pole) is a few pixels among many ground pixels seen under and around it:
// averaging them would dilute it away. A cell hit by this image takes the mean of its ground
// pixels (the newest view wins: the scene in view is the best evidence about it), lowered
// to the lowest prediction of its elevated points; a cell that ever had elevated points
// keeps its lowest value (obstacles do not move, and seeing the ground under a branch does
// not remove the branch). Cells not hit keep what they had.
//
// Thread-safety: pure functions over their arguments.
#ifndef FEDEC_ROBOT_NAV_GROUND_PROJECTION_H_
#define FEDEC_ROBOT_NAV_GROUND_PROJECTION_H_

#include <span>

#include "robot/nav/kinodynamics.h"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0;  // Focal lengths in pixels.
  double fy = 0;
  double cx = 0;  // Principal point in pixels.
  double cy = 0;

  // Square pixels, centred principal point, focal length from the horizontal field of view:
  // fx = (W / 2) / tan(hfov / 2). REQUIRES: width, height > 0, hfov in (0, pi).
  static PinholeCamera FromHorizontalFov(int width, int height, double hfov_rad);
};

// Where the camera sits on the robot. The defaults are the paper's ZED2 on the Terrasentia:
// 120 deg horizontal field of view (in PinholeCamera), 0.37 m above the ground, looking
// straight ahead.
struct CameraMount {
  double forward_m = 0;  // Along body x from the robot's centre.
  double left_m = 0;
  double height_m = 0.37;
  double pitch_down_rad = 0;
};

struct ProjectionOptions {
  double min_depth_m = 0.2;
  double max_depth_m = 12.0;
  double ground_height_m = 0.1;
  double max_point_height_m = 1.0;
};

// What one projection did, for logs and tests.
struct ProjectionStats {
  int pixels_used = 0;
  int pixels_skipped = 0;  // No depth, out of range, too high, or off the grid.
  int cells_updated = 0;
  int elevated_pixels = 0;
};

// The ground point (world x, y) and its height above the ground seen by pixel (u, v) at
// z-depth depth_m; exposed for tests and for painting labels.
Eigen::Vector3d BackProject(const PinholeCamera& camera, const CameraMount& mount,
                            const State& robot, double u, double v, double depth_m);

// Projects `traversability` (values in [0, 1]) with `depth_m` (metres; 0 or non-finite = no
// depth), both row-major camera.height x camera.width images (pixel (u, v) at v * width + u),
// into *map. REQUIRES: both sizes are width * height, map not null.
ProjectionStats ProjectToGround(std::span<const float> traversability,
                                std::span<const float> depth_m, const PinholeCamera& camera,
                                const CameraMount& mount, const State& robot,
                                const ProjectionOptions& options, TraversabilityMap* map);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_GROUND_PROJECTION_H_
