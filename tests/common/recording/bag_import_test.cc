#include "common/recording/bag_import.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/recording/ros1_bag.h"
#include "common/recording/traction_mhe.h"
#include "gtest/gtest.h"

namespace fedec::recording {
namespace {

constexpr int64_t kStart = 1'600'000'000'000'000'000;
constexpr int kW = 64, kH = 48;

std::string TempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_import_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern;
}

ImportOptions Options() {
  ImportOptions o;
  o.intrinsics = {kW, kH, 20, 20, 31.5, 23.5};
  o.extrinsics = {0.25, 0, 0.4, 0, 0.3, 0};
  return o;
}

struct Recording {
  double mu = 0.6, nu = 0.8;
  double seconds = 8;
  bool bumper = false;
  double collide_at_s = -1;  // >= 0: the bumper fires then and the robot stops, pushing.
  int image_width = kW;
};

// A robot driving a gentle S on flat ground of traction (mu, nu): odometry at 50 Hz,
// commands at 10 Hz, colour and depth at 5 Hz (depth = the flat ground's, as the camera
// model sees it), and optionally a bumper (that fires at collide_at_s, if given, when the
// robot stops against something while still commanded forward).
void WriteRecording(const std::string& path, const Recording& r) {
  auto writer = Ros1BagWriter::Create(path);
  ASSERT_TRUE(writer.ok()) << writer.status();
  const CameraModel camera =
      CameraModel::Create(Options().intrinsics, Options().extrinsics).value();
  TimedPose pose;
  TimedCommand c;  // Published at 10 Hz and held by the robot in between.
  for (int i = 0; i <= static_cast<int>(r.seconds * 50); ++i) {
    const double t = i * 0.02;
    const int64_t ns = kStart + static_cast<int64_t>(std::llround(t * 1e9));
    if (i % 5 == 0) {
      c = {t, 1.0, 0.5 * std::sin(0.8 * t)};
      const VelocityCommand command{0, c.v_m_per_s, c.w_rad_per_s};
      ASSERT_TRUE((*writer)->Write("/cmd_vel", ns, command).ok());
    }
    PoseSample p;
    p.stamp_ns = ns;
    p.x_m = pose.x_m, p.y_m = pose.y_m;
    p.qz = std::sin(pose.yaw_rad / 2), p.qw = std::cos(pose.yaw_rad / 2);
    ASSERT_TRUE((*writer)->Write("/odom", ns, p).ok());
    const bool collided = r.collide_at_s >= 0 && t >= r.collide_at_s;
    if (r.bumper && i % 10 == 0) {
      ASSERT_TRUE((*writer)->Write("/bumper", ns, Flag{0, collided}).ok());
    }
    if (i % 10 == 0) {
      RawImage color;
      color.stamp_ns = ns;
      color.width = r.image_width, color.height = kH, color.encoding = "rgb8";
      color.step = 3 * r.image_width;
      color.data.assign(color.step * kH, static_cast<uint8_t>(i % 256));
      RawImage depth;
      depth.stamp_ns = ns;
      depth.width = kW, depth.height = kH, depth.encoding = "32FC1", depth.step = 4 * kW;
      depth.data.resize(depth.step * kH);
      for (int row = 0; row < kH; ++row) {
        for (int col = 0; col < kW; ++col) {
          auto g = camera.Ground(row, col, 20);
          const float m = g ? static_cast<float>(g->axial_depth_m) : NAN;
          std::memcpy(&depth.data[(row * kW + col) * 4], &m, 4);
        }
      }
      ASSERT_TRUE((*writer)->Write("/camera/color/image_raw", ns, color).ok());
      ASSERT_TRUE((*writer)->Write("/camera/depth/image_rect_raw", ns, depth).ok());
    }
    if (collided) continue;  // Stopped: the pose holds while the commands push on.
    for (int j = 0; j < 4; ++j) pose = StepKinodynamic(pose, c, r.mu, r.nu, 0.005);
  }
  ASSERT_TRUE((*writer)->Close().ok());
}

TEST(BagImport, LabelsEveryFrameWithTheTractionOfTheDrive) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  WriteRecording(bag, {});
  uint64_t last_done = 0, last_total = 1;
  auto report = ImportBag(bag, dir + "/data", Options(), [&](uint64_t d, uint64_t t) {
    EXPECT_GE(d, last_done);
    last_done = d, last_total = t;
  });
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(last_done, last_total);
  EXPECT_EQ(report->images, 41u);
  EXPECT_EQ(report->frames_written, 41u);
  EXPECT_EQ(report->segments, 1u);
  auto dataset = data::Dataset::Open(dir + "/data");
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  ASSERT_EQ((*dataset)->size(), 41u);
  EXPECT_FALSE((*dataset)->has_actions());
  // Past the first window the estimate is the drive's traction: within 0.03 (no noise;
  // the 10 Hz model's midpoint steps against the 200 Hz drive and the label byte's
  // rounding remain).
  for (size_t i = 12; i < 36; ++i) {
    auto s = (*dataset)->Get(i);
    ASSERT_TRUE(s.ok());
    ASSERT_GT(cv::countNonZero(s->path), 100) << "frame " << i;
    const double mu = cv::mean(s->mu, s->path)[0] / 255, nu = cv::mean(s->nu, s->path)[0] / 255;
    EXPECT_NEAR(mu, 0.6, 0.03) << "frame " << i;
    EXPECT_NEAR(nu, 0.8, 0.03) << "frame " << i;
    EXPECT_EQ(s->color.at<cv::Vec3b>(0, 0)[0], (i * 10) % 256);
  }
  // The last frame has no future left in the log: nothing to paint.
  EXPECT_EQ(cv::countNonZero((*dataset)->Get(40)->path), 0);
}

// A recording as many robots write theirs, written by ROS's own Python rosbag
// (restamp_bag.py rewrites WriteRecording's bag): a state estimate as PoseStamped or
// PoseWithCovarianceStamped, stamped commands, colour as a png CompressedImage and depth
// as compressedDepth. The import reads the same drive out of it.
TEST(BagImport, ReadsStampedPosesCommandsAndCompressedImagesWrittenByRosTools) {
  const std::string dir = TempDir(), raw = dir + "/raw.bag", bag = dir + "/robot.bag";
  WriteRecording(raw, {});
  const std::string script = std::string(FEDEC_SOURCE_DIR) + "/tests/common/recording/restamp_bag.py";
  const std::string log = dir + "/restamp.log";
  ASSERT_EQ(std::system((script + " " + raw + " " + bag + " > " + log + " 2>&1").c_str()), 0)
      << "restamp_bag.py needs /usr/bin/python3 with python3-rosbag (deploy/bootstrap.sh): "
      << base::ReadFile(log).value_or("");
  for (const char* pose_topic : {"/pose", "/pose_cov"}) {
    SCOPED_TRACE(pose_topic);
    ImportOptions o = Options();
    o.topics.color = "/camera/color/image_raw/compressed";
    o.topics.depth = "/camera/depth/image_rect_raw/compressedDepth";
    o.topics.pose = pose_topic;
    o.topics.command = "/cmd_vel_stamped";
    const std::string out = dir + "/data" + pose_topic;
    auto report = ImportBag(bag, out, o);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_EQ(report->images, 41u);
    EXPECT_EQ(report->frames_written, 41u);
    auto dataset = data::Dataset::Open(out);
    ASSERT_TRUE(dataset.ok()) << dataset.status();
    for (size_t i = 12; i < 36; ++i) {
      auto sample = (*dataset)->Get(i);
      ASSERT_TRUE(sample.ok());
      ASSERT_GT(cv::countNonZero(sample->path), 100) << "frame " << i;
      const double mu = cv::mean(sample->mu, sample->path)[0] / 255;
      EXPECT_NEAR(mu, 0.6, 0.03) << "frame " << i;  // As from the raw bag (test above).
      EXPECT_EQ(sample->color.at<cv::Vec3b>(0, 0)[0], (i * 10) % 256);  // png is lossless.
      EXPECT_GT(cv::countNonZero(sample->depth), 0) << "frame " << i;
    }
  }
}

TEST(BagImport, AppendsToTheFolderARobotTrainsOn) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  WriteRecording(bag, {0.5, 0.5, 3});
  ASSERT_TRUE(ImportBag(bag, dir + "/data", Options()).ok());
  ImportOptions o = Options();
  o.append = true;
  auto second = ImportBag(bag, dir + "/data", o);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->dataset_rows, 2 * second->frames_written);
  EXPECT_EQ((*data::Dataset::Open(dir + "/data"))->size(), second->dataset_rows);
}

TEST(BagImport, WritesBadgrColumnsWhenACollisionTopicIsGiven) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  Recording r;
  r.seconds = 3;
  r.bumper = true;
  WriteRecording(bag, r);
  ImportOptions o = Options();
  o.topics.collision = "/bumper";
  ASSERT_TRUE(ImportBag(bag, dir + "/data", o).ok());
  auto dataset = data::Dataset::Open(dir + "/data");
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  EXPECT_TRUE((*dataset)->has_actions());
  auto last = (*dataset)->Get((*dataset)->size() - 1);
  EXPECT_EQ(last->done.back(), 1);  // The log ends at the last frame.
  EXPECT_EQ(last->collision.back(), 0);
}

// Where the bumper fires the robot stopped against something: a frame whose future path
// reaches that moment paints the stop and the reach ahead of it untraversable (mu = nu = 0
// on the path, as the synthetic world's labels do); frames further back do not.
TEST(BagImport, PaintsTheStopWhereTheCollisionSignalFiresUntraversable) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  Recording r;
  r.seconds = 8;
  r.bumper = true;
  r.collide_at_s = 6;
  WriteRecording(bag, r);
  ImportOptions o = Options();
  o.topics.collision = "/bumper";
  ASSERT_TRUE(ImportBag(bag, dir + "/data", o).ok());
  auto dataset = data::Dataset::Open(dir + "/data");
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  // Frames every 0.2 s: frame k at t = 0.2 k. The path pixels whose mu byte is 0.
  auto stopped_pixels = [&](size_t k) {
    auto sample = (*dataset)->Get(k);
    EXPECT_TRUE(sample.ok());
    cv::Mat zero_mu = (sample->mu == 0) & (sample->path > 0);
    return cv::countNonZero(zero_mu);
  };
  EXPECT_EQ(stopped_pixels(10), 0) << "t = 2 s: the collision is 4 s ahead, past the horizon";
  EXPECT_GT(stopped_pixels(25), 20) << "t = 5 s: the stop is 1 s ahead";
  EXPECT_GT(stopped_pixels(29), 20) << "t = 5.8 s: the stop is just ahead";
  // With no reach the signal does not end the path.
  o.collision_reach_m = 0;
  ASSERT_TRUE(ImportBag(bag, dir + "/no-reach", o).ok());
  auto plain = data::Dataset::Open(dir + "/no-reach");
  ASSERT_TRUE(plain.ok());
  auto s25 = (*plain)->Get(25);
  ASSERT_TRUE(s25.ok());
  EXPECT_LT(cv::countNonZero((s25->mu == 0) & (s25->path > 0)), stopped_pixels(25));
}

TEST(BagImport, NamesAMissingTopicAndListsTheOnesThere) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  WriteRecording(bag, {0.5, 0.5, 1});
  ImportOptions o = Options();
  o.topics.pose = "/ekf/odom";
  auto report = ImportBag(bag, dir + "/data", o);
  ASSERT_EQ(report.status().code(), StatusCode::kNotFound);
  EXPECT_NE(report.status().message().find("/ekf/odom"), std::string::npos);
  EXPECT_NE(report.status().message().find("/odom (nav_msgs/Odometry"), std::string::npos)
      << report.status();
  EXPECT_FALSE(base::PathExists(dir + "/data/data.csv"));
}

TEST(BagImport, NamesTopicAndTimeOfAnImageOfTheWrongSize) {
  const std::string dir = TempDir(), bag = dir + "/drive.bag";
  Recording r;
  r.seconds = 1;
  r.image_width = 60;
  WriteRecording(bag, r);
  auto report = ImportBag(bag, dir + "/data", Options());
  ASSERT_FALSE(report.ok());
  const std::string m(report.status().message());
  EXPECT_NE(m.find("/camera/color/image_raw at 1600000000.000000000 s"), std::string::npos) << m;
  EXPECT_NE(m.find("60x48"), std::string::npos) << m;
  EXPECT_FALSE(base::PathExists(dir + "/data/data.csv"));
}

}  // namespace
}  // namespace fedec::recording
