// The ROS 1 messages a robot's raw log holds, serialised as ROS 1 does (little-endian,
// strings and variable arrays prefixed by a u32 length, fixed arrays bare): camera
// images (sensor_msgs/Image), wheel odometry (nav_msgs/Odometry) and the IMU
// (sensor_msgs/Imu). Their MessageType carries the real md5sum; the definitions are the
// .msg files without comments (a bag written by ROS keeps the comments: a few KB more per
// connection, nothing per message).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_ROSBAG_ROS_MESSAGES_H_
#define FEDEC_TOOLS_ROSBAG_ROS_MESSAGES_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "tools/rosbag/bag_writer.h"

namespace fedec::rosbag {

struct RosHeader {
  uint32_t seq = 0;
  RosTime stamp;
  std::string frame_id;
};

struct ImageMsg {
  RosHeader header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string encoding;  // "bgr8", "16UC1", "32FC1".
  uint8_t is_bigendian = 0;
  uint32_t step = 0;       // Bytes per row.
  std::string_view data;   // step * height bytes; not owned.
};

struct OdometryMsg {
  RosHeader header;
  std::string child_frame_id;
  std::array<double, 3> position{};
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w.
  std::array<double, 36> pose_covariance{};
  std::array<double, 3> linear_velocity{};
  std::array<double, 3> angular_velocity{};
  std::array<double, 36> twist_covariance{};
};

struct ImuMsg {
  RosHeader header;
  std::array<double, 4> orientation{0, 0, 0, 1};
  std::array<double, 9> orientation_covariance{};
  std::array<double, 3> angular_velocity{};
  std::array<double, 9> angular_velocity_covariance{};
  std::array<double, 3> linear_acceleration{};
  std::array<double, 9> linear_acceleration_covariance{};
};

const MessageType& ImageType();
const MessageType& OdometryType();
const MessageType& ImuType();

std::string Serialize(const ImageMsg& msg);
std::string Serialize(const OdometryMsg& msg);
std::string Serialize(const ImuMsg& msg);

}  // namespace fedec::rosbag

#endif  // FEDEC_TOOLS_ROSBAG_ROS_MESSAGES_H_
