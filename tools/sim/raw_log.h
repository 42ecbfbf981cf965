// RawLog: a synthetic robot's raw sensor log as the ROS 1 bag a real robot records, for
// checking `fedec import` against the truth the world knows. The robot drives episodes
// through its world as RobotDataGenerator drives them and the bag holds, on one clock
// (episodes one after another, `episode_gap_s` apart, which splits the log there):
//   /odom            nav_msgs/Odometry at the integration rate (20 Hz): the true pose plus
//                    white Gaussian noise of a GNSS/INS state estimate (position_noise_m,
//                    yaw_noise_rad); its twist is what the wheels report, the command;
//   /cmd_vel         geometry_msgs/Twist at the same rate: the command of the step;
//   /bumper          std_msgs/Bool at the same rate: the robot is in contact;
//   /camera/color/image_raw, /camera/depth/image_rect_raw  sensor_msgs/Image bgr8 and
//                    16UC1 (mm) every `frame_every_steps` planning steps.
// Beside it, the frames' labels as the simulator paints them (PaintWayfastLabels,
// MakeBadgrLabels) are written as a dataset folder: the truth an import is measured on.
//
// Thread-safety: a function; deterministic for the options' seed.
#ifndef FEDEC_TOOLS_SIM_RAW_LOG_H_
#define FEDEC_TOOLS_SIM_RAW_LOG_H_

#include <cstdint>
#include <functional>
#include <string>

#include "common/base/statusor.h"
#include "common/recording/camera_model.h"
#include "tools/sim/robot_data.h"

namespace fedec::sim {

struct RawLogOptions {
  double position_noise_m = 0.02;  // RTK GNSS + IMU: a few centimetres.
  double yaw_noise_rad = 0.01;
  double episode_gap_s = 2.0;
  int64_t start_ns = int64_t{1'700'000'000} * 1'000'000'000;
};

struct RawLogReport {
  int frames = 0;
  int episodes = 0;
  double duration_s = 0;
  recording::CameraIntrinsics intrinsics;  // The robot's camera, as `fedec import` takes it.
  recording::CameraExtrinsics extrinsics;
  std::string camera_toml;  // The same as the [camera] table of `fedec import --config`.
};

// Drives until `frames` frames are logged; writes the bag to `bag_path` and the truth to
// `truth_dir`. progress(frames done, frames) now and then.
StatusOr<RawLogReport> WriteRawLog(const RobotDataOptions& robot, const RawLogOptions& log,
                                   int frames, const std::string& bag_path,
                                   const std::string& truth_dir,
                                   const std::function<void(int, int)>& progress = nullptr);

// The simulator's camera in the importer's terms: intrinsics in the ROS convention (pixel
// centres at integer coordinates) and the camera's pose on base_link (the robot's centre
// on the ground).
recording::CameraIntrinsics IntrinsicsOf(const Camera& camera);
recording::CameraExtrinsics ExtrinsicsOf(const Camera& camera);
// The [camera] table of `fedec import --config` for them.
std::string CameraToml(const recording::CameraIntrinsics& k, const recording::CameraExtrinsics& e);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_RAW_LOG_H_
