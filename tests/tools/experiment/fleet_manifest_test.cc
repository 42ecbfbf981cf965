#include "tools/experiment/fleet_manifest.h"

#include <string>

#include "gtest/gtest.h"

namespace fedec::experiment {
namespace {

constexpr const char* kFleet = R"({"seed": 1, "environments": ["forest", "park"],
  "robots": [{"id": "robot-01", "environment": "forest", "joins_later": false, "dir": "robot-01"},
             {"id": "robot-02", "environment": "park", "joins_later": true, "dir": "/abs/r2"}]})";

TEST(FleetManifest, ReadsRobotsEnvironmentsAndJoiners) {
  StatusOr<FleetManifest> fleet = ParseFleetManifest(kFleet, "/data/fleet");
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  ASSERT_EQ(fleet->robots.size(), 2u);
  EXPECT_EQ(fleet->robots[0].id, "robot-01");
  EXPECT_EQ(fleet->robots[0].dir, "/data/fleet/robot-01");
  EXPECT_FALSE(fleet->robots[0].joins_later);
  EXPECT_EQ(fleet->robots[1].dir, "/abs/r2");
  EXPECT_TRUE(fleet->robots[1].joins_later);
  EXPECT_EQ(fleet->EnvironmentIndex("park"), 1);
  EXPECT_EQ(fleet->EnvironmentIndex("desert"), -1);
}

struct BadCase {
  const char* name;
  const char* json;
  const char* message_part;
};

class FleetManifestRejects : public testing::TestWithParam<BadCase> {};

TEST_P(FleetManifestRejects, MalformedFleetJsonWithAClearError) {
  StatusOr<FleetManifest> fleet = ParseFleetManifest(GetParam().json, "/d");
  ASSERT_FALSE(fleet.ok());
  EXPECT_NE(fleet.status().message().find(GetParam().message_part), std::string::npos)
      << fleet.status().ToString();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FleetManifestRejects,
    testing::Values(
        BadCase{"NotJson", "{robots", "not a JSON object"},
        BadCase{"NoRobots", R"({"environments": []})", "'robots'"},
        BadCase{"EmptyFleet", R"({"environments": ["a"], "robots": []})", "no robot"},
        BadCase{"NoId", R"({"environments": ["a"], "robots": [{"environment": "a", "dir": "x"}]})",
                "'id'"},
        BadCase{
            "BadId",
            R"({"environments": ["a"], "robots": [{"id": "a b", "environment": "a", "dir": "x"}]})",
            "not a valid robot id"},
        BadCase{
            "UnknownEnvironment",
            R"({"environments": ["a"], "robots": [{"id": "r", "environment": "b", "dir": "x"}]})",
            "environment 'b'"},
        BadCase{"DuplicateId",
                R"({"environments": ["a"], "robots": [{"id": "r", "environment": "a", "dir": "x"},
                    {"id": "r", "environment": "a", "dir": "y"}]})",
                "appears twice"}),
    [](const testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fedec::experiment
