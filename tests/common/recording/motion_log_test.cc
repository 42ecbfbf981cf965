// MotionLog: the pose, command and collision streams of a bag written through Debian's
// ROS 1 library, as ReadMotionLog gives them, and the errors it names.
#include "common/recording/motion_log.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::recording {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kT0 = 1'700'000'000'000'000'000;
constexpr int64_t kMs = 1'000'000;

std::string TempPath(const std::string& name) {
  std::string pattern = ::testing::TempDir() + "fedec_motion_log_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern + "/" + name;
}

PoseSample Pose(int64_t stamp_ns, double x_m, double yaw_rad) {
  PoseSample p;
  p.stamp_ns = stamp_ns;
  p.frame_id = "odom";
  p.child_frame_id = "base_link";
  p.x_m = x_m;
  p.qz = std::sin(yaw_rad / 2);
  p.qw = std::cos(yaw_rad / 2);
  return p;
}

// Writes `fill` into a new bag and returns its path.
std::string WriteBag(const std::string& name, const std::function<void(Ros1BagWriter&)>& fill) {
  const std::string path = TempPath(name);
  auto writer = Ros1BagWriter::Create(path);
  EXPECT_TRUE(writer.ok()) << writer.status();
  fill(**writer);
  EXPECT_TRUE((*writer)->Close().ok());
  return path;
}

StatusOr<MotionLog> Read(const std::string& path, const MotionTopics& topics) {
  auto bag = Ros1BagReader::Open(path);
  if (!bag.ok()) return bag.status();
  return ReadMotionLog(**bag, topics);
}

const MotionTopics kTopics{"/odom", "/cmd_vel", "/bumper"};

TEST(ReadMotionLog, GivesStreamsInHeaderTimeFromTheBagsFirstMessage) {
  const std::string path = WriteBag("drive.bag", [](Ros1BagWriter& w) {
    ASSERT_TRUE(w.Write("/cmd_vel", kT0, VelocityCommand{0, 0.5, 0.25}).ok());
    // Header stamps out of bag-time order: the second pose was stamped before the first.
    ASSERT_TRUE(w.Write("/odom", kT0 + 100 * kMs, Pose(kT0 + 300 * kMs, 2.0, 0.5)).ok());
    ASSERT_TRUE(w.Write("/odom", kT0 + 200 * kMs, Pose(kT0 + 100 * kMs, 1.0, -0.5)).ok());
    ASSERT_TRUE(w.Write("/bumper", kT0 + 250 * kMs, Flag{0, true}).ok());
    ASSERT_TRUE(w.Write("/cmd_vel", kT0 + 400 * kMs, VelocityCommand{0, 0.0, -1.0}).ok());
  });
  StatusOr<MotionLog> log = Read(path, kTopics);
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ(log->origin_ns, kT0);
  ASSERT_EQ(log->poses.size(), 2u);
  // Times are differences of integer nanoseconds scaled by 1e-9, yaws come through
  // sin/cos and atan2: a few ulps, hence the tolerances.
  EXPECT_NEAR(log->poses[0].t_s, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(log->poses[0].x_m, 1.0);  // A copy of the written double.
  EXPECT_NEAR(log->poses[0].yaw_rad, -0.5, 1e-12);
  EXPECT_NEAR(log->poses[1].t_s, 0.3, 1e-12);
  EXPECT_NEAR(log->poses[1].yaw_rad, 0.5, 1e-12);
  // geometry_msgs/Twist has no header: its time is the bag time.
  ASSERT_EQ(log->commands.size(), 2u);
  EXPECT_NEAR(log->commands[0].t_s, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(log->commands[0].v_m_per_s, 0.5);  // Copies of written doubles.
  EXPECT_DOUBLE_EQ(log->commands[0].w_rad_per_s, 0.25);
  EXPECT_NEAR(log->commands[1].t_s, 0.4, 1e-12);
  ASSERT_EQ(log->collisions.size(), 1u);
  EXPECT_NEAR(log->collisions[0].t_s, 0.25, 1e-12);
  EXPECT_TRUE(log->collisions[0].value);
}

TEST(ReadMotionLog, WithoutACollisionTopicReadsNone) {
  const std::string path = WriteBag("no_bumper.bag", [](Ros1BagWriter& w) {
    ASSERT_TRUE(w.Write("/odom", kT0, Pose(kT0, 0, 0)).ok());
    ASSERT_TRUE(w.Write("/odom", kT0 + kMs, Pose(kT0 + kMs, 0.1, 0)).ok());
    ASSERT_TRUE(w.Write("/cmd_vel", kT0 + kMs, VelocityCommand{0, 1, 0}).ok());
  });
  StatusOr<MotionLog> log = Read(path, {"/odom", "/cmd_vel", ""});
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_TRUE(log->collisions.empty());
}

struct BadBag {
  const char* name;
  MotionTopics topics;
  std::function<void(Ros1BagWriter&)> fill;
  const char* error;
};

TEST(ReadMotionLog, RejectsWithAnErrorNamingTheProblem) {
  const auto good = [](Ros1BagWriter& w) {
    ASSERT_TRUE(w.Write("/odom", kT0, Pose(kT0, 0, 0)).ok());
    ASSERT_TRUE(w.Write("/odom", kT0 + kMs, Pose(kT0 + kMs, 0.1, 0)).ok());
    ASSERT_TRUE(w.Write("/cmd_vel", kT0 + kMs, VelocityCommand{0, 1, 0}).ok());
    ASSERT_TRUE(w.Write("/bumper", kT0 + kMs, Flag{0, false}).ok());
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const BadBag cases[] = {
      {"missing pose topic", {"/pose", "/cmd_vel", ""}, good,
       "pose topic /pose is not in the bag; it has: "},
      {"pose topic of the wrong type", {"/cmd_vel", "/cmd_vel", ""}, good,
       "pose topic /cmd_vel has type geometry_msgs/Twist, want one of nav_msgs/Odometry"},
      {"command topic of the wrong type", {"/odom", "/odom", ""}, good,
       "command topic /odom has type nav_msgs/Odometry"},
      {"collision topic of the wrong type", {"/odom", "/cmd_vel", "/odom"}, good,
       "collision topic /odom has type nav_msgs/Odometry, want one of std_msgs/Bool"},
      {"non-finite command", kTopics,
       [&](Ros1BagWriter& w) {
         good(w);
         ASSERT_TRUE(w.Write("/cmd_vel", kT0 + 2 * kMs, VelocityCommand{0, nan, 0}).ok());
       },
       "command v nan omega 0 is not finite"},
      {"non-finite pose", kTopics,
       [&](Ros1BagWriter& w) {
         good(w);
         ASSERT_TRUE(w.Write("/odom", kT0 + 2 * kMs, Pose(kT0 + 2 * kMs, nan, 0)).ok());
       },
       "pose is not finite"},
      {"one pose", kTopics,
       [](Ros1BagWriter& w) {
         ASSERT_TRUE(w.Write("/odom", kT0, Pose(kT0, 0, 0)).ok());
         ASSERT_TRUE(w.Write("/cmd_vel", kT0 + kMs, VelocityCommand{0, 1, 0}).ok());
         ASSERT_TRUE(w.Write("/bumper", kT0 + kMs, Flag{0, false}).ok());
       },
       "pose topic /odom has 1 messages; need at least 2"},
  };
  int index = 0;
  for (const BadBag& c : cases) {
    const std::string path = WriteBag("bad" + std::to_string(index++) + ".bag", c.fill);
    StatusOr<MotionLog> log = Read(path, c.topics);
    ASSERT_FALSE(log.ok()) << c.name;
    EXPECT_THAT(std::string(log.status().message()), HasSubstr(c.error)) << c.name;
  }
}

}  // namespace
}  // namespace fedec::recording
