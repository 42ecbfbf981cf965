// Camera: the robot's front RGB-D camera as a pinhole model (the ZED2 of the paper's
// Terrasentia robot: 120 degree horizontal field of view, 0.37 m above the ground), with
// square pixels, pitched down, and the depth noise of a stereo camera (sigma growing with
// the square of the distance, a few dropouts, nothing beyond its range).
//
// Robot frame: x forward, y left, z up. Camera frame: the optical axis is the robot's x
// axis pitched down by pitch_deg; image columns run right, rows run down; pixel (r, c)
// looks through its centre (c + 0.5, r + 0.5).
//
// Thread-safety: immutable after construction.
#ifndef FEDEC_TOOLS_SIM_CAMERA_H_
#define FEDEC_TOOLS_SIM_CAMERA_H_

#include <vector>

#include "opencv2/core.hpp"

namespace fedec::sim {

struct Pose2D {
  float x = 0, y = 0;  // Robot centre, metres.
  float yaw = 0;       // Heading, radians from +x towards +y.
};

struct CameraSpec {
  int width = 128;
  int height = 96;
  float hfov_deg = 120.0f;
  float height_m = 0.37f;
  float pitch_deg = 12.0f;            // Down from the horizon.
  float forward_offset_m = 0.25f;     // From the robot centre to the lens.
  float max_range_m = 20.0f;          // Depth beyond this reads 0 ("no return").
  float depth_noise_per_m2 = 0.004f;  // Sigma of depth noise = this * z^2 (metres).
  float dropout = 0.01f;              // Share of depth pixels with no return.
};

class Camera {
 public:
  explicit Camera(const CameraSpec& spec);

  const CameraSpec& spec() const { return spec_; }
  float focal_px() const { return focal_px_; }

  // The lens position in the world for a robot at `pose`.
  cv::Vec3f Origin(const Pose2D& pose) const;
  // The unit ray of pixel (row, col) in the world. REQUIRES: inside the image.
  cv::Vec3f Ray(const Pose2D& pose, int row, int col) const;
  // The depth a camera reports for a hit at distance t along pixel (row, col)'s ray: the
  // distance along the optical axis.
  float AxialDepth(int row, int col, float t) const {
    return t * axial_[static_cast<size_t>(row) * spec_.width + col];
  }
  // The smallest and largest azimuth (robot frame, radians, left positive) of column
  // `col`'s rays, for culling.
  float ColumnAzimuthMin(int col) const { return az_min_[col]; }
  float ColumnAzimuthMax(int col) const { return az_max_[col]; }

 private:
  CameraSpec spec_;
  float focal_px_;
  std::vector<cv::Vec3f> rays_robot_;  // Per pixel, robot frame, unit.
  std::vector<float> axial_;           // Per pixel, cosine to the optical axis.
  std::vector<float> az_min_, az_max_;
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_CAMERA_H_
