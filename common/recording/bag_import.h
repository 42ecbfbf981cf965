// BagImport: a robot's own ROS 1 recording turned into a dataset folder in the WayFAST
// format (common/data/FORMAT.md) with WayFAST's self-supervised labels, the step that
// lets a fleet train on what its robots recorded instead of on a synthetic world.
//
// Pipeline (two passes over the bag, so that no more than a few images are in memory):
//   1. the motion streams (pose, commands, optional collision signal; motion_log.h) are
//      resampled on a 10 Hz grid and split at gaps (trajectory.h), and mu, nu are
//      estimated along them by moving-horizon estimation over 2 s (traction_mhe.h);
//   2. every colour image is paired with the depth image nearest in time (within
//      depth_sync_tolerance_s), both are decoded (image_decode.h) and resized to the
//      output size, and the future path over horizon_s from the image's time is painted
//      through the camera model with the estimated traction (path_labels.h). With a
//      collision topic, BADGR's actions / collision / done columns are added
//      (badgr_columns.h).
// Images whose time has no pose (outside every segment) are skipped and counted; a
// malformed message or an image of the wrong size is an error naming the topic and the
// time. data.csv is replaced atomically at the end (DatasetWriter): a folder's index is
// always complete, and with `append` the new rows follow the ones already there.
//
// Thread-safety: a function; one import per output folder at a time.
#ifndef FEDEC_COMMON_RECORDING_BAG_IMPORT_H_
#define FEDEC_COMMON_RECORDING_BAG_IMPORT_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/recording/camera_model.h"
#include "common/recording/path_labels.h"
#include "common/recording/traction_mhe.h"
#include "common/recording/traction_track.h"
#include "common/recording/trajectory.h"

namespace fedec::recording {

struct ImportTopics {
  std::string color = "/camera/color/image_raw";       // Image or CompressedImage.
  std::string depth = "/camera/depth/image_rect_raw";  // Image or CompressedImage.
  std::string pose = "/odom";                          // Odometry or a state estimate.
  std::string command = "/cmd_vel";                    // Twist or TwistStamped.
  std::string collision;                               // std_msgs/Bool; empty = none.
};

struct ImportOptions {
  ImportTopics topics;
  CameraIntrinsics intrinsics;  // Of the recorded colour images.
  CameraExtrinsics extrinsics;
  int out_width = 0, out_height = 0;  // 0 = the recorded size.
  double horizon_s = 3.0;             // Future path painted into each image.
  // With a collision topic: where the signal fires the future path ends, and the robot's
  // pose there plus this stretch ahead of it are painted mu = nu = 0 (traction_track.h);
  // the default is the synthetic world's (a 0.3 m robot radius plus 0.35 m).
  double collision_reach_m = 0.65;
  double min_frame_interval_s = 0;    // Skip images closer than this to the last one kept.
  double depth_sync_tolerance_s = 0.02;
  bool center_window = true;  // traction_track.h.
  TrajectoryOptions trajectory;
  MheOptions mhe;
  PathLabelOptions path;
  int badgr_horizon = 8;
  double badgr_step_s = 0.25;
  bool append = false;
  int png_compression = 1;
};

struct ImportReport {
  std::string bag;
  double duration_s = 0;
  size_t segments = 0;
  size_t images = 0;  // Colour images on the colour topic.
  size_t frames_written = 0;
  size_t skipped_no_pose = 0;       // Image time outside every trajectory segment.
  size_t skipped_no_depth = 0;      // No depth image within the tolerance.
  size_t skipped_interval = 0;      // min_frame_interval_s.
  size_t dataset_rows = 0;          // data.csv rows after the import.
  double mean_mu = 0, mean_nu = 0;  // Over the grid samples.
  double mu_observed_share = 0, nu_observed_share = 0;
  bool badgr_columns = false;
  std::vector<int64_t> frame_stamps_ns;         // Of each written row, in order.
  std::vector<TractionTrack::Sample> traction;  // Grid samples, times since the bag's start.
  int64_t origin_ns = 0;                        // The bag's first message.
};

// progress(done, total) counts messages over both passes.
using ImportProgress = std::function<void(uint64_t done, uint64_t total)>;

// Errors: the bag (open, missing topic, wrong type, malformed message: naming the topic
// and the time), an image whose size differs from the intrinsics', the output folder.
StatusOr<ImportReport> ImportBag(const std::string& bag_path, const std::string& out_dir,
                                 const ImportOptions& options,
                                 const ImportProgress& progress = nullptr);

}  // namespace fedec::recording

#endif  // FEDEC_COMMON_RECORDING_BAG_IMPORT_H_
