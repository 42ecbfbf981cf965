// Renderer: draws what the robot's camera sees in a World by casting one ray per pixel
// against the ground plane and the obstacles (culled per image column by azimuth and
// range), shading with the world's lighting, and adding sensor noise: a colour image
// (8-bit BGR), a depth image (16-bit millimetres along the optical axis, 0 = no return)
// and, for labelling and tests, what each pixel hit.
//
// Thread-safety: Render is a pure function of its arguments and the Rng it advances.
#ifndef FEDEC_TOOLS_SIM_RENDERER_H_
#define FEDEC_TOOLS_SIM_RENDERER_H_

#include "tools/sim/camera.h"
#include "tools/sim/rng.h"
#include "tools/sim/world.h"

namespace fedec::sim {

struct Frame {
  cv::Mat color;     // CV_8UC3, BGR.
  cv::Mat depth;     // CV_16UC1, millimetres.
  cv::Mat hit_kind;  // CV_8UC1: static_cast<uint8_t>(Hit::Kind).
  cv::Mat obstacle;  // CV_32SC1: obstacle index, -1 for ground and sky.
  cv::Mat point;     // CV_32FC3: world point hit (x, y, z); undefined for sky.
};

// Beyond this distance rays count as sky (haze makes everything sky-coloured there).
inline constexpr float kRenderRangeM = 45.0f;

Frame Render(const World& world, const Camera& camera, const Pose2D& pose, Rng& rng);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_RENDERER_H_
