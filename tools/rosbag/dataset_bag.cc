#include "tools/rosbag/dataset_bag.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <system_error>

#include "common/base/check.h"
#include "common/recording/image_decode.h"
#include "common/recording/ros1_bag.h"
#include "fmt/format.h"

namespace fedec::rosbag {
namespace {

constexpr char kColorTopic[] = "/camera/color/image_raw";
constexpr char kDepthTopic[] = "/camera/depth/image_rect_raw";
constexpr char kOdometryTopic[] = "/odom";
constexpr char kImuTopic[] = "/imu/data";

// The bag's clock starts here: ROS reads time 0 as "no time" and drops such messages.
constexpr int64_t kStartNs = int64_t{1'700'000'000} * 1'000'000'000;

int64_t StampNs(double t_s) { return kStartNs + std::llround(t_s * 1e9); }

// Writes one message and counts it in its stream's account.
Status WriteCounted(recording::Ros1BagWriter& bag, const std::string& topic, int64_t stamp_ns,
                    const recording::BagMessage& message, StreamAccount* stream) {
  RETURN_IF_ERROR(bag.Write(topic, stamp_ns, message));
  stream->messages += 1;
  stream->serialized_bytes += recording::SerializedBytes(message);
  return OkStatus();
}

// Writes one camera frame (colour, depth) of sample `index`.
Status WriteFrame(recording::Ros1BagWriter& bag, const data::Sample& sample, size_t index,
                  int64_t stamp_ns, BagAccount* account) {
  if (sample.color.type() != CV_8UC3 || sample.depth.type() != CV_16UC1) {
    return InvalidArgumentError(
        fmt::format("sample {}: colour type {} / depth type {}, expected 8UC3 / 16UC1", index,
                    sample.color.type(), sample.depth.type()));
  }
  RETURN_IF_ERROR(WriteCounted(bag, kColorTopic, stamp_ns,
                               recording::ToRawImage(sample.color, "bgr8", stamp_ns, "camera_color_optical_frame"),
                               &account->color));
  return WriteCounted(bag, kDepthTopic, stamp_ns,
                      recording::ToRawImage(sample.depth, "16UC1", stamp_ns, "camera_depth_optical_frame"),
                      &account->depth);
}

Status WriteOdometry(recording::Ros1BagWriter& bag, double t, BagAccount* account) {
  recording::PoseSample m;
  m.stamp_ns = StampNs(t);
  m.frame_id = "odom";
  m.child_frame_id = "base_link";
  m.x_m = t * 1.0;
  m.vx_m_per_s = 1.0;
  return WriteCounted(bag, kOdometryTopic, m.stamp_ns, m, &account->odometry);
}

Status WriteImu(recording::Ros1BagWriter& bag, double t, BagAccount* account) {
  recording::ImuSample m;
  m.stamp_ns = StampNs(t);
  m.frame_id = "imu_link";
  m.az = 9.81;
  return WriteCounted(bag, kImuTopic, m.stamp_ns, m, &account->imu);
}

}  // namespace

StatusOr<BagAccount> WriteDatasetBag(const data::SampleSource& samples, const RecordingRates& rates,
                                     const std::string& path,
                                     const std::function<void(size_t, size_t)>& progress) {
  CHECK(rates.camera_hz > 0 && rates.odometry_hz > 0 && rates.imu_hz > 0);
  ASSIGN_OR_RETURN(std::unique_ptr<recording::Ros1BagWriter> bag,
                   recording::Ros1BagWriter::Create(path));
  BagAccount account;
  const size_t frames = samples.size();
  account.duration_s = double(frames) / rates.camera_hz;
  // Streams of n = ceil(duration * rate) messages at i / rate, merged in time order.
  auto count = [&](double hz) {
    return uint64_t(std::ceil(double(frames) * hz / rates.camera_hz - 1e-9));
  };
  const uint64_t odometry_n = count(rates.odometry_hz);
  const uint64_t imu_n = count(rates.imu_hz);
  size_t frame = 0;
  uint64_t odometry = 0, imu = 0;
  while (frame < frames || odometry < odometry_n || imu < imu_n) {
    const double t_frame = frame < frames ? frame / rates.camera_hz : INFINITY;
    const double t_odometry = odometry < odometry_n ? odometry / rates.odometry_hz : INFINITY;
    const double t_imu = imu < imu_n ? imu / rates.imu_hz : INFINITY;
    if (t_frame <= t_odometry && t_frame <= t_imu) {
      ASSIGN_OR_RETURN(data::Sample sample, samples.Get(frame));
      RETURN_IF_ERROR(WriteFrame(*bag, sample, frame, StampNs(t_frame), &account)
                          .WithContext("writing " + path));
      ++frame;
      if (progress && (frame % 32 == 0 || frame == frames)) progress(frame, frames);
    } else if (t_odometry <= t_imu) {
      RETURN_IF_ERROR(WriteOdometry(*bag, t_odometry, &account));
      ++odometry;
    } else {
      RETURN_IF_ERROR(WriteImu(*bag, t_imu, &account));
      ++imu;
    }
  }
  RETURN_IF_ERROR(bag->Close());
  std::error_code ec;
  account.file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return UnavailableError(fmt::format("size of bag '{}': {}", path, ec.message()));
  return account;
}

}  // namespace fedec::rosbag
