// DatasetBag: a dataset's frames written as the ROS 1 bag a robot would have recorded them
// in, the raw log central learning uploads (the paper's Table II: 1.8 GB of rosbag). Every
// sample is one camera frame: its colour image as sensor_msgs/Image "bgr8" and its depth
// as sensor_msgs/Image "16UC1" (millimetres), both stamped k / camera_hz; wheel odometry
// (nav_msgs/Odometry) and the IMU (sensor_msgs/Imu) run at their own rates over the same
// span, duration = frames / camera_hz. Their values are synthetic (a straight drive at
// 1 m/s; the dataset keeps no trajectory); their sizes are fixed by the message types, and
// the bag is uncompressed, so the byte count does not depend on them. The bag is written by
// Debian's ROS 1 library (common/recording/ros1_bag.h) with the installed message
// definitions, its clock starting at 1.7e9 s (ROS reads time 0 as "no time"): `rosbag
// play` and the ROS tools read every message, and `rosbag check` asks for no migration.
//
// Byte accounting (BagAccount): file_bytes is the whole .bag file, what an upload sends;
// per stream, the messages and their serialised bytes (the MSG_DATA record's data); what
// remains (record headers, CONNECTION, INDEX_DATA and CHUNK_INFO records, the 4096-byte
// bag header) is container_bytes().
//
// Thread-safety: a function; `samples` must allow Get().
#ifndef FEDEC_TOOLS_ROSBAG_DATASET_BAG_H_
#define FEDEC_TOOLS_ROSBAG_DATASET_BAG_H_

#include <cstdint>
#include <functional>
#include <string>

#include "common/base/statusor.h"
#include "common/data/sample.h"

namespace fedec::rosbag {

struct RecordingRates {
  double camera_hz = 15;    // An Intel RealSense D435's colour and depth streams.
  double odometry_hz = 50;  // Wheel odometry.
  double imu_hz = 200;
};

struct StreamAccount {
  uint64_t messages = 0;
  uint64_t serialized_bytes = 0;
};

struct BagAccount {
  uint64_t file_bytes = 0;
  double duration_s = 0;
  StreamAccount color, depth, odometry, imu;
  uint64_t message_bytes() const {
    return color.serialized_bytes + depth.serialized_bytes + odometry.serialized_bytes +
           imu.serialized_bytes;
  }
  uint64_t container_bytes() const { return file_bytes - message_bytes(); }
};

// Writes every sample of `samples` into a new bag at `path`, calling progress(frames done,
// frames) now and then. REQUIRES: rates all > 0. Errors: a sample that fails to load, an
// image that is not 8UC3 colour / 16UC1 depth, the file.
StatusOr<BagAccount> WriteDatasetBag(const data::SampleSource& samples, const RecordingRates& rates,
                                     const std::string& path,
                                     const std::function<void(size_t, size_t)>& progress = nullptr);

}  // namespace fedec::rosbag

#endif  // FEDEC_TOOLS_ROSBAG_DATASET_BAG_H_
