// Labels made the way WayFAST and BADGR make them, from a logged episode.
//
// WayFAST: the robot's future footprint (track_width_m wide along its future centre
// path) is painted into the image where the camera sees it: path = 255 there, and mu, nu
// = the traction of the terrain under each painted pixel (round(255 * value)). Where the
// robot's future ends in a collision, the footprint of the stopped robot and the part of
// the obstacle it runs into (up to the body's height) are painted with mu = nu = 0: a
// robot that pushes against a tree makes no progress, so WayFAST's estimator reads zero
// traction there. Pixels off the footprint are 0 in all three images.
//
// BADGR: the commands of the next `horizon` planning steps, collision[t] = 1 from the
// step in which the robot collided on, and done[t] = 1 for steps past the end of a log
// that ended without a collision (their actions repeat the last command).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_SIM_LABELS_H_
#define FEDEC_COMMON_SIM_LABELS_H_

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/sim/episode.h"
#include "common/sim/renderer.h"

namespace fedec::sim {

struct WayfastLabels {
  cv::Mat path;  // CV_8UC1.
  cv::Mat mu;    // CV_8UC1.
  cv::Mat nu;    // CV_8UC1.
};

// `future`: the robot's states from the frame's pose on (integration-step resolution).
WayfastLabels PaintWayfastLabels(const World& world, const RobotSpec& robot, const Frame& frame,
                                 std::span<const RobotState> future);

struct BadgrLabels {
  std::vector<std::array<float, 2>> actions;
  std::vector<uint8_t> collision;
  std::vector<uint8_t> done;
};

// The labels of a frame taken at the start of planning step `step` of `episode`.
// REQUIRES: 0 <= step < episode.steps(), horizon >= 1.
BadgrLabels MakeBadgrLabels(const Episode& episode, int step, int horizon);

}  // namespace fedec::sim

#endif  // FEDEC_COMMON_SIM_LABELS_H_
