// `fedec bench fleet` end to end on a tiny fleet: the real fedec-server child, the real
// robots' encoder and uploads, the JSON contract of DESIGN.md §3.
#include <cstdlib>
#include <string>

#include "common/base/files.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace fedec {
namespace {

// Runs `fedec bench fleet` on 6 robots in 2 environments for 2 rounds with `flags`.
nlohmann::json RunTinyFleet(const std::string& flags) {
  const std::string fedec = std::string(FEDEC_BINARY_DIR) + "/tools/fedec/fedec";
  const std::string json = std::string(::testing::TempDir()) + "/bench_fleet_run_test.json";
  const std::string command = fedec + " bench fleet --robots 6 --environments 2 --rounds 2 " +
                              "--workers 3 --server-log-level warning " + flags + " --json " +
                              json + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  StatusOr<std::string> text = base::ReadFile(json);
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? nlohmann::json::parse(*text) : nlohmann::json::object();
}

TEST(BenchFleet, TinyFleetCompletesRoundsWithDeltasAndReportsTheServer) {
  nlohmann::json out = RunTinyFleet("");
  ASSERT_TRUE(out.contains("per_round")) << out.dump();
  EXPECT_EQ(out["robots"], 6);
  EXPECT_EQ(out["update_variants"], 16) << "the default";
  EXPECT_EQ(out["params"], 540673) << "badgr-lite";
  EXPECT_GT(out["round_s_median"].get<double>(), 0);
  EXPECT_GT(out["server_peak_rss_mb"].get<double>(), 1);
  EXPECT_GT(out["server_cpu_s"].get<double>(), 0);
  EXPECT_GE(out["server_fds_peak"].get<int>(), 6) << "one socket per robot at least";
  EXPECT_GT(out["join_s"].get<double>(), 0);
  EXPECT_GE(out["join_cluster"].get<int>(), 0) << "the joiner sits in environment 0's cluster";
  ASSERT_EQ(out["per_round"].size(), 2u);
  for (const auto& r : out["per_round"]) {
    EXPECT_EQ(r["uploads_ok"], 6);
    EXPECT_EQ(r["failures"], 0);
    EXPECT_EQ(r["clusters"], 2) << r.dump();
    EXPECT_EQ(r["clustered"], 6);
    EXPECT_GE(r["dbscan_s"].get<double>(), 0) << "scraped from /metrics";
    EXPECT_GT(r["aggregation_s"].get<double>(), 0);
    EXPECT_GT(r["client_encode_s"].get<double>(), 0) << "the variants, before the timed phases";
  }
  EXPECT_EQ(out["per_round"][0]["delta_uploads"], 0) << "no cluster model yet";
  EXPECT_EQ(out["per_round"][1]["delta_uploads"], 6) << "deltas against the cluster models";
}

TEST(BenchFleet, RobotsEncodingTheirOwnUpdatesInsideTheRoundAlsoComplete) {
  nlohmann::json out = RunTinyFleet("--update-variants 0");
  ASSERT_TRUE(out.contains("per_round")) << out.dump();
  EXPECT_EQ(out["update_variants"], 0);
  for (const auto& r : out["per_round"]) {
    EXPECT_EQ(r["uploads_ok"], 6);
    EXPECT_EQ(r["failures"], 0);
    // Exactly 0: the field is the report's default, never a measured time, when nothing is
    // encoded before the round.
    EXPECT_EQ(r["client_encode_s"].get<double>(), 0);
  }
  EXPECT_EQ(out["per_round"][1]["delta_uploads"], 6);
}

}  // namespace
}  // namespace fedec
