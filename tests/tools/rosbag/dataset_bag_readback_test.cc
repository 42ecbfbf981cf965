// WriteDatasetBag's bags read back whole by Debian's ROS 1 library and accepted by the ROS
// tools: every message there, every image pixel-identical, no migration asked for.
#include <cstdlib>
#include <string>

#include "common/base/files.h"
#include "common/recording/image_decode.h"
#include "common/recording/ros1_bag.h"
#include "gtest/gtest.h"
#include "tools/rosbag/dataset_bag.h"

namespace fedec::rosbag {
namespace {

class Frames : public data::SampleSource {
 public:
  size_t size() const override { return 4; }
  StatusOr<data::Sample> Get(size_t index) const override {
    data::Sample s;
    s.color = cv::Mat(5, 7, CV_8UC3);
    s.depth = cv::Mat(5, 7, CV_16UC1);
    cv::RNG rng(index + 1);  // Its own generator: every Get(i) returns the same pixels.
    rng.fill(s.color, cv::RNG::UNIFORM, 0, 256);
    rng.fill(s.depth, cv::RNG::UNIFORM, 300, 20000);
    return s;
  }
};

std::string TempBag() {
  std::string pattern = ::testing::TempDir() + "fedec_dataset_bag_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern + "/run.bag";
}

TEST(DatasetBagReadBack, TheRealLibraryReadsEveryMessageAndEveryPixel) {
  const std::string path = TempBag();
  auto account = WriteDatasetBag(Frames(), {10, 50, 100}, path);
  ASSERT_TRUE(account.ok()) << account.status();
  auto bag = recording::Ros1BagReader::Open(path);
  ASSERT_TRUE(bag.ok()) << bag.status();
  std::map<std::string, uint64_t> count;
  size_t color = 0, depth = 0;
  const Frames frames;
  Status s = (*bag)->ForEach(
      {"/camera/color/image_raw", "/camera/depth/image_rect_raw", "/odom", "/imu/data"},
      [&](const std::string& topic, int64_t time_ns, const recording::BagMessage& m) {
        EXPECT_GT(time_ns, 0);  // ROS drops messages stamped at time 0.
        ++count[topic];
        if (topic == "/camera/color/image_raw") {
          auto got = recording::DecodeColor(std::get<recording::RawImage>(m));
          EXPECT_TRUE(got.ok());
          EXPECT_EQ(cv::norm(*got, frames.Get(color++)->color, cv::NORM_INF), 0);
        } else if (topic == "/camera/depth/image_rect_raw") {
          auto got = recording::DecodeDepth(std::get<recording::RawImage>(m));
          EXPECT_TRUE(got.ok());
          EXPECT_EQ(cv::norm(*got, frames.Get(depth++)->depth, cv::NORM_INF), 0);
        }
        return OkStatus();
      });
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_EQ(count["/camera/color/image_raw"], account->color.messages);
  EXPECT_EQ(count["/camera/depth/image_rect_raw"], account->depth.messages);
  EXPECT_EQ(count["/odom"], account->odometry.messages);
  EXPECT_EQ(count["/imu/data"], account->imu.messages);
  EXPECT_EQ(color, 4u);
}

TEST(DatasetBagReadBack, RosbagCheckNeedsNoMigration) {
  if (std::system("command -v rosbag > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "rosbag (python3-rosbag) is not installed; deploy/bootstrap.sh installs it";
  }
  const std::string path = TempBag();
  ASSERT_TRUE(WriteDatasetBag(Frames(), {10, 50, 100}, path).ok());
  const std::string out = path + ".check";
  ASSERT_EQ(std::system(("rosbag check " + path + " > " + out + " 2>&1").c_str()), 0);
  EXPECT_NE(base::ReadFile(out).value().find("does not need any migrations"), std::string::npos)
      << base::ReadFile(out).value();
}

}  // namespace
}  // namespace fedec::rosbag
