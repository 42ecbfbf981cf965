// Oracle traversability: what a perfect WayFAST would predict for a rendered frame, read
// from the synthetic world instead of a model (`fedec nav --oracle`), so that navigation
// failures can be told apart as the planner's or the model's.
//
// Per pixel: ground -> the mu of the terrain under the hit point; an obstacle -> 0 (it stops
// the robot: the projection drops points above the robot's reach, so canopy and high
// branches do not count); sky -> NaN (no prediction). Also the frame's depth in metres, as
// ProjectToGround takes it, and the sim camera's geometry in this library's terms.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_NAV_ORACLE_TRAVERSABILITY_H_
#define FEDEC_TOOLS_NAV_ORACLE_TRAVERSABILITY_H_

#include <vector>

#include "tools/sim/camera.h"
#include "tools/sim/renderer.h"
#include "tools/sim/world.h"
#include "robot/nav/ground_projection.h"

namespace fedec::nav {

// Row-major, frame size.
std::vector<float> OracleTraversability(const sim::World& world, const sim::Frame& frame);

// CV_16UC1 millimetres (0 = no return) -> row-major metres (0 = no return).
std::vector<float> DepthMetres(const sim::Frame& frame);

// The sim's pixel (row r, col c) looks through (c + 0.5, r + 0.5) of an image whose
// principal point is its centre: here, integer pixel coordinates with cx = (W - 1) / 2.
robot::nav::PinholeCamera CameraOf(const sim::Camera& camera);
robot::nav::CameraMount MountOf(const sim::CameraSpec& spec);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_ORACLE_TRAVERSABILITY_H_
