#include "tools/rosbag/dataset_bag.h"

#include <cmath>
#include <cstring>
#include <memory>

#include "common/base/check.h"
#include "tools/rosbag/bag_writer.h"
#include "tools/rosbag/ros_messages.h"
#include "fmt/format.h"

namespace fedec::rosbag {
namespace {

constexpr char kColorTopic[] = "/camera/color/image_raw";
constexpr char kDepthTopic[] = "/camera/depth/image_rect_raw";
constexpr char kOdometryTopic[] = "/odom";
constexpr char kImuTopic[] = "/imu/data";

// The rows of `image` without padding (a cv::Mat may have a stride).
std::string PixelBytes(const cv::Mat& image) {
  const size_t row_bytes = image.cols * image.elemSize();
  std::string bytes(row_bytes * image.rows, '\0');
  for (int r = 0; r < image.rows; ++r) {
    std::memcpy(bytes.data() + r * row_bytes, image.ptr(r), row_bytes);
  }
  return bytes;
}

// Writes one camera frame (colour, depth) of sample `index`.
// Writes one serialised message and counts it in its stream's account.
Status WriteCounted(BagWriter& bag, const std::string& topic, const MessageType& type,
                    RosTime stamp, const std::string& bytes, StreamAccount* stream) {
  RETURN_IF_ERROR(bag.Write(topic, type, stamp, bytes));
  stream->messages += 1;
  stream->serialized_bytes += bytes.size();
  return OkStatus();
}

Status WriteFrame(BagWriter& bag, const data::Sample& sample, size_t index, RosTime stamp,
                  BagAccount* account) {
  if (sample.color.type() != CV_8UC3 || sample.depth.type() != CV_16UC1) {
    return InvalidArgumentError(
        fmt::format("sample {}: colour type {} / depth type {}, expected 8UC3 / 16UC1", index,
                    sample.color.type(), sample.depth.type()));
  }
  const uint32_t seq = static_cast<uint32_t>(index);
  const std::string color_pixels = PixelBytes(sample.color);
  const std::string depth_pixels = PixelBytes(sample.depth);
  ImageMsg color{{seq, stamp, "camera_color_optical_frame"},
                 uint32_t(sample.color.rows),
                 uint32_t(sample.color.cols),
                 "bgr8",
                 0,
                 uint32_t(sample.color.cols * 3),
                 color_pixels};
  ImageMsg depth{{seq, stamp, "camera_depth_optical_frame"},
                 uint32_t(sample.depth.rows),
                 uint32_t(sample.depth.cols),
                 "16UC1",
                 0,
                 uint32_t(sample.depth.cols * 2),
                 depth_pixels};
  RETURN_IF_ERROR(
      WriteCounted(bag, kColorTopic, ImageType(), stamp, Serialize(color), &account->color));
  return WriteCounted(bag, kDepthTopic, ImageType(), stamp, Serialize(depth), &account->depth);
}

Status WriteOdometry(BagWriter& bag, uint64_t seq, double t, BagAccount* account) {
  OdometryMsg m;
  m.header = {uint32_t(seq), RosTime::FromSeconds(t), "odom"};
  m.child_frame_id = "base_link";
  m.position = {t * 1.0, 0, 0};
  m.linear_velocity = {1.0, 0, 0};
  return WriteCounted(bag, kOdometryTopic, OdometryType(), m.header.stamp, Serialize(m),
                      &account->odometry);
}

Status WriteImu(BagWriter& bag, uint64_t seq, double t, BagAccount* account) {
  ImuMsg m;
  m.header = {uint32_t(seq), RosTime::FromSeconds(t), "imu_link"};
  m.linear_acceleration = {0, 0, 9.81};
  return WriteCounted(bag, kImuTopic, ImuType(), m.header.stamp, Serialize(m), &account->imu);
}

}  // namespace

StatusOr<BagAccount> WriteDatasetBag(const data::SampleSource& samples, const RecordingRates& rates,
                                     const std::string& path,
                                     const std::function<void(size_t, size_t)>& progress) {
  CHECK(rates.camera_hz > 0 && rates.odometry_hz > 0 && rates.imu_hz > 0);
  ASSIGN_OR_RETURN(std::unique_ptr<BagWriter> bag, BagWriter::Create(path));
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
      RETURN_IF_ERROR(WriteFrame(*bag, sample, frame, RosTime::FromSeconds(t_frame), &account)
                          .WithContext("writing " + path));
      ++frame;
      if (progress && (frame % 32 == 0 || frame == frames)) progress(frame, frames);
    } else if (t_odometry <= t_imu) {
      RETURN_IF_ERROR(WriteOdometry(*bag, odometry, t_odometry, &account));
      ++odometry;
    } else {
      RETURN_IF_ERROR(WriteImu(*bag, imu, t_imu, &account));
      ++imu;
    }
  }
  RETURN_IF_ERROR(bag->Close());
  account.file_bytes = bag->bytes_written();
  return account;
}

}  // namespace fedec::rosbag
