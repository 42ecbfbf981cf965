#include "tools/sim/fleet.h"

#include <cstdlib>

#include "common/base/files.h"
#include "common/data/dataset.h"
#include "tools/sim/preview.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace fedec::sim {
namespace {

std::string TempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_fleet_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern;
}

TEST(Fleet, DefaultIsThePapersNinePlusTwo) {
  FleetSpec spec;
  auto robots = PlanFleet(spec);
  ASSERT_EQ(robots.size(), 11u);
  int per_env[3] = {0, 0, 0};
  for (size_t i = 0; i < robots.size(); ++i) {
    EXPECT_EQ(robots[i].joins_later, i >= 9);
    EXPECT_GE(robots[i].samples, 450);
    EXPECT_LE(robots[i].samples, 1000);
    if (!robots[i].joins_later) ++per_env[static_cast<int>(robots[i].environment)];
  }
  EXPECT_EQ(per_env[0], 3);
  EXPECT_EQ(per_env[1], 3);
  EXPECT_EQ(per_env[2], 3);
  EXPECT_EQ(robots[0].id, "robot-01");
}

TEST(Fleet, RejectsBadSpecs) {
  FleetSpec spec;
  spec.samples_min = 10;
  spec.samples_max = 5;
  EXPECT_FALSE(ValidateFleetSpec(spec).ok());
  spec = FleetSpec{};
  spec.robots = 0;
  spec.new_robots = 0;
  EXPECT_FALSE(ValidateFleetSpec(spec).ok());
}

TEST(Fleet, WritesReadableDatasetsAndFleetJsonIdenticallyForAnyThreadCount) {
  FleetSpec spec;
  spec.robots = 3;
  spec.new_robots = 1;
  spec.samples_min = 3;
  spec.samples_max = 5;
  spec.height = 48;
  spec.width = 64;
  spec.seed = 77;
  const std::string one = TempDir(), two = TempDir();
  int last_done = 0;
  auto report = WriteFleet(one, spec, 1, [&](int done, int) { last_done = done; });
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_TRUE(WriteFleet(two, spec, 2).ok());
  EXPECT_EQ(last_done, report->samples);
  EXPECT_GT(report->frames_per_s, 0);

  auto json = nlohmann::json::parse(base::ReadFile(one + "/fleet.json").value());
  ASSERT_EQ(json["robots"].size(), 4u);
  EXPECT_EQ(json["robots"][3]["joins_later"], true);
  EXPECT_EQ(json["robots"][1]["environment"], "park");
  for (const auto& r : json["robots"]) {
    const std::string dir = one + "/" + r["dir"].get<std::string>();
    auto dataset = data::Dataset::Open(dir);
    ASSERT_TRUE(dataset.ok()) << dataset.status();
    EXPECT_EQ(static_cast<int>((*dataset)->size()), r["samples"].get<int>());
    EXPECT_TRUE((*dataset)->has_actions());
    EXPECT_EQ((*dataset)->height(), 48);
    for (const char* file :
         {"/data.csv", "/color/000002.png", "/depth/000001.png", "/mu/000000.png"}) {
      EXPECT_EQ(base::ReadFile(dir + file).value(),
                base::ReadFile(two + "/" + r["dir"].get<std::string>() + file).value())
          << file;
    }
  }
}

TEST(Preview, ContactSheetHasARowPerEnvironment) {
  FleetSpec spec;
  spec.height = 48;
  spec.width = 64;
  cv::Mat sheet = MakeContactSheet(spec, 2);
  EXPECT_EQ(sheet.cols, 2 * 3 * 64 * 2);
  EXPECT_EQ(sheet.rows, 3 * (48 * 2 + 18));
}

}  // namespace
}  // namespace fedec::sim
