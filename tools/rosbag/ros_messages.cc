#include "tools/rosbag/ros_messages.h"

#include <cstring>

namespace fedec::rosbag {
namespace {

constexpr char kSeparator[] =
    "================================================================================\n";

constexpr char kHeaderDef[] =
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";

class Serializer {
 public:
  template <typename T>
  void Put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));  // x86-64 and ARM64 robots are little-endian.
    out_.append(bytes, sizeof(T));
  }
  void PutString(std::string_view s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    out_.append(s);
  }
  template <size_t N>
  void PutDoubles(const std::array<double, N>& values) {
    for (double v : values) Put<double>(v);
  }
  void PutHeader(const RosHeader& h) {
    Put<uint32_t>(h.seq);
    Put<uint32_t>(h.stamp.sec);
    Put<uint32_t>(h.stamp.nsec);
    PutString(h.frame_id);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace

const MessageType& ImageType() {
  static const MessageType* type = new MessageType{
      "sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743",
      std::string("std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
                  "uint8 is_bigendian\nuint32 step\nuint8[] data\n") +
          kSeparator + kHeaderDef};
  return *type;
}

const MessageType& OdometryType() {
  static const MessageType* type = new MessageType{
      "nav_msgs/Odometry", "cd5e73d190d741a2f92e81eda573aca7",
      std::string("std_msgs/Header header\nstring child_frame_id\n"
                  "geometry_msgs/PoseWithCovariance pose\n"
                  "geometry_msgs/TwistWithCovariance twist\n") +
          kSeparator + kHeaderDef + kSeparator +
          "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\n"
          "float64[36] covariance\n" +
          kSeparator + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" +
          kSeparator + "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n" +
          kSeparator +
          "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n" +
          kSeparator +
          "MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\n"
          "float64[36] covariance\n" +
          kSeparator + "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n" +
          kSeparator + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"};
  return *type;
}

const MessageType& ImuType() {
  static const MessageType* type = new MessageType{
      "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2",
      std::string("std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
                  "float64[9] orientation_covariance\n"
                  "geometry_msgs/Vector3 angular_velocity\n"
                  "float64[9] angular_velocity_covariance\n"
                  "geometry_msgs/Vector3 linear_acceleration\n"
                  "float64[9] linear_acceleration_covariance\n") +
          kSeparator + kHeaderDef + kSeparator +
          "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n" +
          kSeparator + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"};
  return *type;
}

std::string Serialize(const ImageMsg& m) {
  Serializer s;
  s.PutHeader(m.header);
  s.Put<uint32_t>(m.height);
  s.Put<uint32_t>(m.width);
  s.PutString(m.encoding);
  s.Put<uint8_t>(m.is_bigendian);
  s.Put<uint32_t>(m.step);
  s.PutString(m.data);
  return s.Take();
}

std::string Serialize(const OdometryMsg& m) {
  Serializer s;
  s.PutHeader(m.header);
  s.PutString(m.child_frame_id);
  s.PutDoubles(m.position);
  s.PutDoubles(m.orientation);
  s.PutDoubles(m.pose_covariance);
  s.PutDoubles(m.linear_velocity);
  s.PutDoubles(m.angular_velocity);
  s.PutDoubles(m.twist_covariance);
  return s.Take();
}

std::string Serialize(const ImuMsg& m) {
  Serializer s;
  s.PutHeader(m.header);
  s.PutDoubles(m.orientation);
  s.PutDoubles(m.orientation_covariance);
  s.PutDoubles(m.angular_velocity);
  s.PutDoubles(m.angular_velocity_covariance);
  s.PutDoubles(m.linear_acceleration);
  s.PutDoubles(m.linear_acceleration_covariance);
  return s.Take();
}

}  // namespace fedec::rosbag
