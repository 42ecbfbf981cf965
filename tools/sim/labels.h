// Labels made the way WayFAST and BADGR make them, from a logged episode.
//
// WayFAST: the robot's future footprint (track_width_m wide along its future centre
// path) is painted into the image where the camera sees it: path = 255 there, and mu, nu
// = the traction of the terrain under each painted pixel (round(255 * value)). Where the
// robot's future ends in a collision, the footprint of the stopped robot and the part of
// the obstacle it runs into (up to the body's height + 0.1 m) are painted with
// mu = nu = 0: a robot that pushes against a tree makes no progress, so WayFAST's
// estimator reads zero traction there.
//
// Deviation from WayFAST (documented; measured in docs/navigation.md, "The obstacle labels"): every visible
// obstacle pixel no higher than the body's height + 0.1 m whose world point lies within
// `WayfastLabelOptions::obstacle_reach_m` (1.0 m: 0.7 m past the body's 0.3 m radius) of
// the future centre path is painted path = 255, mu = nu = 0 as well, not only the face
// of the obstacle a drive ended on. It stands for the contact and proximity events
// (bumper, short-range depth) a real robot logs along its drive: an obstacle that close
// to the path is one the footprint would touch with a small swerve. WayFAST's own labels
// cover an obstacle only where a recorded drive ended on it, which left most obstacle
// pixels without any loss (the trained models predicted mu_hat 0.13-0.43 on obstacles).
// Obstacle parts above the body (a high branch), obstacles farther from the path and
// all ground pixels off the footprint stay unlabelled (0 in all three images); ground
// pixels keep their terrain's mu, nu.
//
// BADGR: the commands of the next `horizon` planning steps, collision[t] = 1 from the
// step in which the robot collided on, and done[t] = 1 for steps past the end of a log
// that ended without a collision (their actions repeat the last command).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_SIM_LABELS_H_
#define FEDEC_TOOLS_SIM_LABELS_H_

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tools/sim/episode.h"
#include "tools/sim/renderer.h"

namespace fedec::sim {

struct WayfastLabels {
  cv::Mat path;  // CV_8UC1.
  cv::Mat mu;    // CV_8UC1.
  cv::Mat nu;    // CV_8UC1.
};

struct WayfastLabelOptions {
  // Obstacle pixels no higher than the body + 0.1 m whose world point lies within this
  // distance of the future centre path are labelled path = 255, mu = nu = 0 (see the top).
  float obstacle_reach_m = 1.0f;
};

// `future`: the robot's states from the frame's pose on (integration-step resolution).
WayfastLabels PaintWayfastLabels(const World& world, const RobotSpec& robot, const Frame& frame,
                                 std::span<const RobotState> future,
                                 const WayfastLabelOptions& options = {});

struct BadgrLabels {
  std::vector<std::array<float, 2>> actions;
  std::vector<uint8_t> collision;
  std::vector<uint8_t> done;
};

// The labels of a frame taken at the start of planning step `step` of `episode`.
// REQUIRES: 0 <= step < episode.steps(), horizon >= 1.
BadgrLabels MakeBadgrLabels(const Episode& episode, int step, int horizon);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_LABELS_H_
