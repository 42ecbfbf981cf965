// The adapter between fedec's plain message structs and Debian's ROS 1 libraries. This is
// the only file that includes ROS headers; it is compiled as C++17 (see ros1_bag.h).
#include "common/recording/ros1_bag.h"

#include <cinttypes>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "fmt/format.h"
#include "geometry_msgs/PoseStamped.h"
#include "geometry_msgs/PoseWithCovarianceStamped.h"
#include "geometry_msgs/Twist.h"
#include "geometry_msgs/TwistStamped.h"
#include "nav_msgs/Odometry.h"
#include "rosbag/bag.h"
#include "rosbag/view.h"
#include "sensor_msgs/CompressedImage.h"
#include "sensor_msgs/Image.h"
#include "sensor_msgs/Imu.h"
#include "std_msgs/Bool.h"

namespace fedec::recording {
namespace {

int64_t Nanoseconds(const ros::Time& t) { return static_cast<int64_t>(t.toNSec()); }

ros::Time RosTime(int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

PoseSample FromPose(const std_msgs::Header& header, const geometry_msgs::Pose& pose) {
  PoseSample out;
  out.stamp_ns = Nanoseconds(header.stamp);
  out.frame_id = header.frame_id;
  out.x_m = pose.position.x;
  out.y_m = pose.position.y;
  out.z_m = pose.position.z;
  out.qx = pose.orientation.x;
  out.qy = pose.orientation.y;
  out.qz = pose.orientation.z;
  out.qw = pose.orientation.w;
  return out;
}

// The message as type T; throws when the library cannot make one of it (its md5sum differs
// from the installed definition's) and what the deserialiser throws for a malformed one.
template <class T>
boost::shared_ptr<T> Instantiate(const rosbag::MessageInstance& m) {
  boost::shared_ptr<T> msg = m.instantiate<T>();
  if (!msg) {
    throw std::runtime_error(fmt::format("md5sum {} is not the installed definition's {}",
                                         m.getMD5Sum(), ros::message_traits::md5sum<T>()));
  }
  return msg;
}

// One decoder a message type fedec reads; each throws what Instantiate throws.
BagMessage DecodeImage(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<sensor_msgs::Image>(m);
  RawImage out;
  out.stamp_ns = Nanoseconds(msg->header.stamp);
  out.frame_id = msg->header.frame_id;
  out.height = msg->height;
  out.width = msg->width;
  out.encoding = msg->encoding;
  out.is_bigendian = msg->is_bigendian;
  out.step = msg->step;
  out.data = std::move(msg->data);
  return BagMessage(std::move(out));
}

BagMessage DecodeCompressedImage(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<sensor_msgs::CompressedImage>(m);
  CompressedImage out;
  out.stamp_ns = Nanoseconds(msg->header.stamp);
  out.frame_id = msg->header.frame_id;
  out.format = msg->format;
  out.data = std::move(msg->data);
  return BagMessage(std::move(out));
}

BagMessage DecodeOdometry(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<nav_msgs::Odometry>(m);
  PoseSample out = FromPose(msg->header, msg->pose.pose);
  out.child_frame_id = msg->child_frame_id;
  out.vx_m_per_s = msg->twist.twist.linear.x;
  out.vy_m_per_s = msg->twist.twist.linear.y;
  out.wz_rad_per_s = msg->twist.twist.angular.z;
  return BagMessage(std::move(out));
}

BagMessage DecodePoseStamped(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<geometry_msgs::PoseStamped>(m);
  return BagMessage(FromPose(msg->header, msg->pose));
}

BagMessage DecodePoseWithCovarianceStamped(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<geometry_msgs::PoseWithCovarianceStamped>(m);
  return BagMessage(FromPose(msg->header, msg->pose.pose));
}

// An unstamped command is stamped with its bag time, the only time it has.
BagMessage DecodeTwist(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<geometry_msgs::Twist>(m);
  return BagMessage(VelocityCommand{Nanoseconds(m.getTime()), msg->linear.x, msg->angular.z});
}

BagMessage DecodeTwistStamped(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<geometry_msgs::TwistStamped>(m);
  return BagMessage(
      VelocityCommand{Nanoseconds(msg->header.stamp), msg->twist.linear.x, msg->twist.angular.z});
}

BagMessage DecodeImu(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<sensor_msgs::Imu>(m);
  ImuSample out;
  out.stamp_ns = Nanoseconds(msg->header.stamp);
  out.frame_id = msg->header.frame_id;
  out.qx = msg->orientation.x, out.qy = msg->orientation.y;
  out.qz = msg->orientation.z, out.qw = msg->orientation.w;
  out.wx = msg->angular_velocity.x, out.wy = msg->angular_velocity.y;
  out.wz = msg->angular_velocity.z;
  out.ax = msg->linear_acceleration.x, out.ay = msg->linear_acceleration.y;
  out.az = msg->linear_acceleration.z;
  return BagMessage(std::move(out));
}

BagMessage DecodeBool(const rosbag::MessageInstance& m) {
  auto msg = Instantiate<std_msgs::Bool>(m);
  return BagMessage(Flag{Nanoseconds(m.getTime()), msg->data != 0});
}

struct TypeDecoder {
  const char* type;
  BagMessage (*decode)(const rosbag::MessageInstance&);
};
constexpr TypeDecoder kDecoders[] = {
    {"sensor_msgs/Image", DecodeImage},
    {"sensor_msgs/CompressedImage", DecodeCompressedImage},
    {"nav_msgs/Odometry", DecodeOdometry},
    {"geometry_msgs/PoseStamped", DecodePoseStamped},
    {"geometry_msgs/PoseWithCovarianceStamped", DecodePoseWithCovarianceStamped},
    {"geometry_msgs/Twist", DecodeTwist},
    {"geometry_msgs/TwistStamped", DecodeTwistStamped},
    {"std_msgs/Bool", DecodeBool},
    {"sensor_msgs/Imu", DecodeImu},
};

// The message as fedec's struct; UNIMPLEMENTED for a type fedec does not read. Throws
// what Instantiate throws.
StatusOr<BagMessage> Decode(const rosbag::MessageInstance& m) {
  const std::string& type = m.getDataType();
  std::string known;
  for (const TypeDecoder& d : kDecoders) {
    if (type == d.type) return d.decode(m);
    known += fmt::format("{}{}", known.empty() ? "" : ", ", d.type);
  }
  return UnimplementedError(fmt::format("type {} is not one fedec reads ({})", type, known));
}

std_msgs::Header Header(int64_t stamp_ns, const std::string& frame_id) {
  std_msgs::Header h;
  h.stamp = RosTime(stamp_ns);
  h.frame_id = frame_id;
  return h;
}

sensor_msgs::Image ToRos(const RawImage& in) {
  sensor_msgs::Image msg;
  msg.header = Header(in.stamp_ns, in.frame_id);
  msg.height = in.height;
  msg.width = in.width;
  msg.encoding = in.encoding;
  msg.is_bigendian = in.is_bigendian;
  msg.step = in.step;
  msg.data = in.data;
  return msg;
}

sensor_msgs::CompressedImage ToRos(const CompressedImage& in) {
  sensor_msgs::CompressedImage msg;
  msg.header = Header(in.stamp_ns, in.frame_id);
  msg.format = in.format;
  msg.data = in.data;
  return msg;
}

nav_msgs::Odometry ToRos(const PoseSample& in) {
  nav_msgs::Odometry msg;
  msg.header = Header(in.stamp_ns, in.frame_id);
  msg.child_frame_id = in.child_frame_id;
  msg.pose.pose.position.x = in.x_m;
  msg.pose.pose.position.y = in.y_m;
  msg.pose.pose.position.z = in.z_m;
  msg.pose.pose.orientation.x = in.qx;
  msg.pose.pose.orientation.y = in.qy;
  msg.pose.pose.orientation.z = in.qz;
  msg.pose.pose.orientation.w = in.qw;
  msg.twist.twist.linear.x = in.vx_m_per_s;
  msg.twist.twist.linear.y = in.vy_m_per_s;
  msg.twist.twist.angular.z = in.wz_rad_per_s;
  return msg;
}

geometry_msgs::Twist ToRos(const VelocityCommand& in) {
  geometry_msgs::Twist msg;
  msg.linear.x = in.v_m_per_s;
  msg.angular.z = in.w_rad_per_s;
  return msg;
}

std_msgs::Bool ToRos(const Flag& in) {
  std_msgs::Bool msg;
  msg.data = in.value ? 1 : 0;
  return msg;
}

sensor_msgs::Imu ToRos(const ImuSample& in) {
  sensor_msgs::Imu msg;
  msg.header = Header(in.stamp_ns, in.frame_id);
  msg.orientation.x = in.qx, msg.orientation.y = in.qy;
  msg.orientation.z = in.qz, msg.orientation.w = in.qw;
  msg.angular_velocity.x = in.wx, msg.angular_velocity.y = in.wy;
  msg.angular_velocity.z = in.wz;
  msg.linear_acceleration.x = in.ax, msg.linear_acceleration.y = in.ay;
  msg.linear_acceleration.z = in.az;
  return msg;
}

}  // namespace

uint64_t SerializedBytes(const BagMessage& message) {
  return std::visit(
      [](const auto& m) -> uint64_t { return ros::serialization::serializationLength(ToRos(m)); },
      message);
}

std::string FormatRosTime(int64_t time_ns) {
  const char* sign = time_ns < 0 ? "-" : "";
  const uint64_t abs_ns =
      time_ns < 0 ? 0 - static_cast<uint64_t>(time_ns) : static_cast<uint64_t>(time_ns);
  return fmt::format("{}{}.{:09d} s", sign, abs_ns / 1000000000u, abs_ns % 1000000000u);
}

struct Ros1BagReader::Impl {
  std::string path;
  mutable rosbag::Bag bag;
};

Ros1BagReader::Ros1BagReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Ros1BagReader::~Ros1BagReader() = default;

StatusOr<std::unique_ptr<Ros1BagReader>> Ros1BagReader::Open(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    return NotFoundError(fmt::format("opening bag '{}': no such readable file", path));
  }
  try {
    impl->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return DataLossError(fmt::format("opening bag '{}': {}", path, e.what()));
  }
  return std::unique_ptr<Ros1BagReader>(new Ros1BagReader(std::move(impl)));
}

BagSummary Ros1BagReader::Summary() const {
  BagSummary out;
  rosbag::View all(impl_->bag);
  if (all.size() == 0) return out;
  out.begin_ns = Nanoseconds(all.getBeginTime());
  out.end_ns = Nanoseconds(all.getEndTime());
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    bool seen = false;
    for (const TopicInfo& t : out.topics) seen = seen || t.topic == c->topic;
    if (seen) continue;
    rosbag::View one(impl_->bag, rosbag::TopicQuery(c->topic));
    out.topics.push_back({c->topic, c->datatype, one.size()});
  }
  return out;
}

Status Ros1BagReader::ForEach(const std::vector<std::string>& topics, const Visitor& visit) const {
  rosbag::View view(impl_->bag, rosbag::TopicQuery(topics));
  for (const rosbag::MessageInstance& m : view) {
    const int64_t time_ns = Nanoseconds(m.getTime());
    const std::string where = fmt::format("bag '{}', topic {} at {} ({})", impl_->path,
                                          m.getTopic(), FormatRosTime(time_ns), m.getDataType());
    StatusOr<BagMessage> message = UnknownError("not decoded");
    try {
      message = Decode(m);
    } catch (const std::exception& e) {
      return DataLossError(fmt::format("{}: malformed message: {}", where, e.what()));
    }
    if (!message.ok()) return message.status().WithContext(where);
    RETURN_IF_ERROR(visit(m.getTopic(), time_ns, *message).WithContext(where));
  }
  return OkStatus();
}

struct Ros1BagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  bool closed = false;
};

Ros1BagWriter::Ros1BagWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Ros1BagWriter::~Ros1BagWriter() {
  if (!impl_->closed) Close().IgnoreError();
}

StatusOr<std::unique_ptr<Ros1BagWriter>> Ros1BagWriter::Create(const std::string& path, bool lz4) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  try {
    impl->bag.open(path, rosbag::bagmode::Write);
    if (lz4) impl->bag.setCompression(rosbag::compression::LZ4);
  } catch (const std::exception& e) {
    return UnavailableError(fmt::format("creating bag '{}': {}", path, e.what()));
  }
  return std::unique_ptr<Ros1BagWriter>(new Ros1BagWriter(std::move(impl)));
}

Status Ros1BagWriter::Write(const std::string& topic, int64_t time_ns, const BagMessage& message) {
  if (time_ns <= 0 || time_ns >= (int64_t{1} << 32) * 1000000000) {
    return InvalidArgumentError(fmt::format(
        "writing topic {} to bag '{}': time {} is not a ROS time (0 < t < 2^32 s; ROS reads 0 "
        "as no time)",
        topic, impl_->path, FormatRosTime(time_ns)));
  }
  try {
    const ros::Time t = RosTime(time_ns);
    std::visit([&](const auto& m) { impl_->bag.write(topic, t, ToRos(m)); }, message);
  } catch (const std::exception& e) {
    return UnavailableError(fmt::format("writing topic {} at {} to bag '{}': {}", topic,
                                        FormatRosTime(time_ns), impl_->path, e.what()));
  }
  return OkStatus();
}

Status Ros1BagWriter::Close() {
  if (impl_->closed) return OkStatus();
  impl_->closed = true;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    return UnavailableError(fmt::format("closing bag '{}': {}", impl_->path, e.what()));
  }
  return OkStatus();
}

}  // namespace fedec::recording
