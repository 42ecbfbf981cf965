// CameraFrame: what the planner's learned predictors need from one RGB-D camera image,
// in the encodings a dataset sample stores (common/data/FORMAT.md): 8-bit BGR colour and
// 16-bit depth in millimetres along the optical axis (0 = no return), both at the
// camera's resolution. It is the planner's own camera interface, so that the product does
// not depend on where frames come from: a robot's camera driver, a recorded bag, or the
// synthetic world (tools/nav/sim_camera_frame.h converts a rendered sim::Frame).
//
// The cv::Mat members share pixels with whatever they were built from (OpenCV's
// reference-counted headers): building one copies no image.
#ifndef FEDEC_ROBOT_NAV_CAMERA_FRAME_H_
#define FEDEC_ROBOT_NAV_CAMERA_FRAME_H_

#include "opencv2/core.hpp"

namespace fedec::robot::nav {

struct CameraFrame {
  cv::Mat color;  // CV_8UC3, BGR.
  cv::Mat depth;  // CV_16UC1, millimetres; empty when the camera has no depth.
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_CAMERA_FRAME_H_
