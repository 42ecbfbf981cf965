// ToCameraFrame: the planner's view (robot/nav/camera_frame.h) of a frame the synthetic
// world rendered: its colour and depth images, shared, not copied. What only the world
// knows (what each pixel hit, obstacle indices, world points) stays behind, so a
// predictor fed through this sees exactly what a robot's camera would give it.
#ifndef FEDEC_TOOLS_NAV_SIM_CAMERA_FRAME_H_
#define FEDEC_TOOLS_NAV_SIM_CAMERA_FRAME_H_

#include "robot/nav/camera_frame.h"
#include "tools/sim/renderer.h"

namespace fedec::nav {

inline robot::nav::CameraFrame ToCameraFrame(const sim::Frame& frame) {
  return robot::nav::CameraFrame{frame.color, frame.depth};
}

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_SIM_CAMERA_FRAME_H_
