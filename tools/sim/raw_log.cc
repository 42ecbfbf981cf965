#include "tools/sim/raw_log.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "common/data/dataset_writer.h"
#include "common/recording/image_decode.h"
#include "common/recording/ros1_bag.h"
#include "fmt/format.h"
#include "tools/sim/environment.h"
#include "tools/sim/labels.h"

namespace fedec::sim {
namespace {

constexpr const char* kColor = "/camera/color/image_raw";
constexpr const char* kDepth = "/camera/depth/image_rect_raw";

struct Logger {
  const World& world;
  const Camera& camera;
  const RobotDataOptions& robot;
  const RawLogOptions& log;
  recording::Ros1BagWriter& bag;
  data::DatasetWriter& truth;
  Rng& rng;
  int frames = 0;

  // The motion streams of `e` from t0_ns on, one message each per integration step.
  Status WriteMotion(const Episode& e, int64_t t0_ns) {
    const int64_t dt_ns = std::llround(robot.robot.dt_s * 1e9);
    const int substeps = robot.robot.substeps();
    for (size_t k = 0; k < e.states.size(); ++k) {
      const int64_t t = t0_ns + static_cast<int64_t>(k) * dt_ns;
      const auto& c = e.commands[std::min(k / substeps, e.commands.size() - 1)];
      const Pose2D& p = e.states[k].pose;
      recording::PoseSample odom;
      odom.stamp_ns = t;
      odom.frame_id = "odom";
      odom.child_frame_id = "base_link";
      odom.x_m = p.x + rng.Normal(0, log.position_noise_m);
      odom.y_m = p.y + rng.Normal(0, log.position_noise_m);
      const double yaw = p.yaw + rng.Normal(0, log.yaw_noise_rad);
      odom.qz = std::sin(yaw / 2), odom.qw = std::cos(yaw / 2);
      odom.vx_m_per_s = c[0], odom.wz_rad_per_s = c[1];
      RETURN_IF_ERROR(bag.Write("/odom", t, odom));
      RETURN_IF_ERROR(bag.Write("/cmd_vel", t, recording::VelocityCommand{t, c[0], c[1]}));
      RETURN_IF_ERROR(bag.Write("/bumper", t, recording::Flag{t, e.states[k].collided}));
    }
    return OkStatus();
  }

  // The frame at the start of `step`, in the bag and, with its labels, in the truth.
  Status WriteFrame(const Episode& e, int step, int64_t t0_ns) {
    const int substeps = robot.robot.substeps();
    const size_t first = static_cast<size_t>(step) * substeps;
    const size_t last =
        std::min(e.states.size(), first + static_cast<size_t>(robot.path_steps) * substeps + 1);
    const std::vector<RobotState> future(e.states.begin() + static_cast<long>(first),
                                         e.states.begin() + static_cast<long>(last));
    const Frame frame = Render(world, camera, e.states[first].pose, rng);
    const int64_t t = t0_ns + std::llround(step * robot.robot.step_s * 1e9);
    RETURN_IF_ERROR(bag.Write(kColor, t, recording::ToRawImage(frame.color, "bgr8", t, "camera_color")));
    RETURN_IF_ERROR(bag.Write(kDepth, t, recording::ToRawImage(frame.depth, "16UC1", t, "camera_color")));
    const WayfastLabels w = PaintWayfastLabels(world, robot.robot, frame, future);
    BadgrLabels b = MakeBadgrLabels(e, step, robot.action_steps);
    data::Sample s{frame.color,
                   frame.depth,
                   w.path,
                   w.mu,
                   w.nu,
                   std::move(b.actions),
                   std::move(b.collision),
                   std::move(b.done)};
    ++frames;
    return truth.Append(s);
  }
};

}  // namespace

recording::CameraIntrinsics IntrinsicsOf(const Camera& camera) {
  const CameraSpec& s = camera.spec();
  // The simulator's pixel (r, c) looks through (c + 0.5, r + 0.5) with the centre at W/2.
  return {s.width,
          s.height,
          camera.focal_px(),
          camera.focal_px(),
          0.5 * s.width - 0.5,
          0.5 * s.height - 0.5};
}

recording::CameraExtrinsics ExtrinsicsOf(const Camera& camera) {
  const CameraSpec& s = camera.spec();
  return {s.forward_offset_m, 0, s.height_m, 0, s.pitch_deg * CV_PI / 180, 0};
}

std::string CameraToml(const recording::CameraIntrinsics& k, const recording::CameraExtrinsics& e) {
  const double deg = 180 / CV_PI;
  return fmt::format(
      "[camera]\nwidth = {}\nheight = {}\nfx = {:.17g}\nfy = {:.17g}\ncx = {:.17g}\n"
      "cy = {:.17g}\nx_m = {:.17g}\ny_m = {:.17g}\nz_m = {:.17g}\nroll_deg = {:.17g}\n"
      "pitch_deg = {:.17g}\nyaw_deg = {:.17g}\n",
      k.width, k.height, k.fx, k.fy, k.cx, k.cy, e.x_m, e.y_m, e.z_m, e.roll_rad * deg,
      e.pitch_rad * deg, e.yaw_rad * deg);
}

StatusOr<RawLogReport> WriteRawLog(const RobotDataOptions& robot, const RawLogOptions& log,
                                   int frames, const std::string& bag_path,
                                   const std::string& truth_dir,
                                   const std::function<void(int, int)>& progress) {
  Rng rng(robot.seed);
  Rng world_rng = rng.Fork(1), camera_rng = rng.Fork(2);
  const std::unique_ptr<World> world = BuildWorld(robot.environment, world_rng);
  const Camera camera(VaryCamera(robot.camera, camera_rng));
  ASSIGN_OR_RETURN(std::unique_ptr<recording::Ros1BagWriter> bag,
                   recording::Ros1BagWriter::Create(bag_path));
  ASSIGN_OR_RETURN(std::unique_ptr<data::DatasetWriter> truth,
                   data::DatasetWriter::Create(truth_dir));
  Logger logger{*world, camera, robot, log, *bag, *truth, rng};
  RawLogReport report;
  int64_t t0_ns = log.start_ns;
  while (logger.frames < frames) {
    const Episode e = DriveEpisode(*world, robot.robot, robot.drive, rng);
    RETURN_IF_ERROR(logger.WriteMotion(e, t0_ns));
    const int offset = static_cast<int>(rng.Int(0, robot.frame_every_steps - 1));
    for (int step = offset; step < e.steps() && logger.frames < frames;
         step += robot.frame_every_steps) {
      RETURN_IF_ERROR(logger.WriteFrame(e, step, t0_ns));
      if (progress) progress(logger.frames, frames);
    }
    ++report.episodes;
    const double seconds = robot.robot.dt_s * static_cast<double>(e.states.size() - 1);
    t0_ns += std::llround((seconds + log.episode_gap_s) * 1e9);
  }
  RETURN_IF_ERROR(bag->Close());
  RETURN_IF_ERROR(truth->Finish());
  report.frames = logger.frames;
  report.duration_s = static_cast<double>(t0_ns - log.start_ns) * 1e-9 - log.episode_gap_s;
  report.intrinsics = IntrinsicsOf(camera);
  report.extrinsics = ExtrinsicsOf(camera);
  report.camera_toml = CameraToml(report.intrinsics, report.extrinsics);
  return report;
}

}  // namespace fedec::sim
