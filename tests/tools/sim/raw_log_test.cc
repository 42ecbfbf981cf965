// A synthetic robot's raw log: a bag the real ROS library reads whole, the ROS tools
// accept, and from which `fedec import` recovers the simulator's labels.
#include "tools/sim/raw_log.h"

#include <cstdlib>

#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/recording/bag_import.h"
#include "common/recording/ros1_bag.h"
#include "gtest/gtest.h"
#include "tools/recording_check/label_agreement.h"

namespace fedec::sim {
namespace {

std::string TempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_rawlog_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern;
}

RobotDataOptions Robot(Environment env) {
  RobotDataOptions o;
  o.environment = env;
  o.seed = 11;
  o.camera.width = 64;
  o.camera.height = 48;
  return o;
}

TEST(RawLog, TheRealLibraryReadsEveryMessage) {
  const std::string dir = TempDir();
  auto report = WriteRawLog(Robot(Environment::kPark), {}, 10, dir + "/r.bag", dir + "/truth");
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->frames, 10);
  auto bag = recording::Ros1BagReader::Open(dir + "/r.bag");
  ASSERT_TRUE(bag.ok()) << bag.status();
  const recording::BagSummary summary = (*bag)->Summary();
  ASSERT_EQ(summary.topics.size(), 5u);
  uint64_t odom = 0, images = 0, read = 0, total = 0;
  for (const auto& t : summary.topics) {
    total += t.messages;
    if (t.topic == "/odom") odom = t.messages;
    if (t.topic == "/camera/color/image_raw") images = t.messages;
  }
  EXPECT_EQ(images, 10u);
  EXPECT_GT(odom, 10u * 10);  // 20 Hz against frames every 0.5 s.
  std::vector<std::string> topics;
  for (const auto& t : summary.topics) topics.push_back(t.topic);
  ASSERT_TRUE((*bag)
                  ->ForEach(topics,
                            [&](const std::string&, int64_t t, const recording::BagMessage&) {
                              EXPECT_GT(t, 0);
                              ++read;
                              return OkStatus();
                            })
                  .ok());
  EXPECT_EQ(read, total);  // Nothing dropped (ROS drops messages stamped at time 0).
  auto truth = data::Dataset::Open(dir + "/truth");
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_EQ((*truth)->size(), 10u);
  if (std::system("command -v rosbag > /dev/null 2>&1") == 0) {
    const std::string out = dir + "/check.txt";
    ASSERT_EQ(std::system(("rosbag check " + dir + "/r.bag > " + out + " 2>&1").c_str()), 0);
    EXPECT_NE(base::ReadFile(out).value().find("does not need any migrations"), std::string::npos)
        << base::ReadFile(out).value();
  }
}

TEST(RawLog, ImportRecoversTheSimulatorsPathAndTraction) {
  const std::string dir = TempDir();
  auto report = WriteRawLog(Robot(Environment::kParking), {}, 24, dir + "/r.bag", dir + "/truth");
  ASSERT_TRUE(report.ok()) << report.status();
  recording::ImportOptions o;
  o.intrinsics = report->intrinsics;
  o.extrinsics = report->extrinsics;
  o.topics.collision = "/bumper";
  auto imported = recording::ImportBag(dir + "/r.bag", dir + "/imported", o);
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->frames_written, 24u);
  auto truth = data::Dataset::Open(dir + "/truth");
  auto mine = data::Dataset::Open(dir + "/imported");
  ASSERT_TRUE(truth.ok() && mine.ok());
  auto agreement = recording_check::CompareLabels(**truth, **mine);
  ASSERT_TRUE(agreement.ok()) << agreement.status();
  // Same camera, same poses up to 2 cm of noise: the footprints overlap closely. The
  // imported masks miss what the simulator paints on obstacles near the path.
  EXPECT_GT(agreement->pooled_iou(), 0.6);
  uint64_t ground_pixels = 0;
  double mu_error = 0;
  for (const auto& [name, e] : agreement->terrains) {
    if (name == "obstacle") continue;
    ground_pixels += e.pixels;
    mu_error += e.mu_abs_sum;
  }
  ASSERT_GT(ground_pixels, 100u);
  EXPECT_LT(mu_error / ground_pixels, 0.12);  // Mean |mu error| on the terrain pixels.
  // BADGR's columns: the same actions and collisions as the simulator's.
  for (size_t i = 0; i < (*truth)->size(); ++i) {
    auto t = (*truth)->Get(i);
    auto m = (*mine)->Get(i);
    ASSERT_TRUE(t.ok() && m.ok());
    ASSERT_EQ(t->actions.size(), m->actions.size());
    for (size_t k = 0; k < t->actions.size(); ++k) {
      if (t->done[k]) continue;  // Past the log's end the action is a repeat.
      EXPECT_FLOAT_EQ(t->actions[k][0], m->actions[k][0]) << "row " << i << " step " << k;
    }
    EXPECT_EQ(t->collision, m->collision) << "row " << i;
  }
}

}  // namespace
}  // namespace fedec::sim
