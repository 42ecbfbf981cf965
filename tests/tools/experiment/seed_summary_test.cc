#include "tools/experiment/seed_summary.h"

#include <vector>

#include "gtest/gtest.h"

namespace fedec::experiment {
namespace {

using nlohmann::json;

json Mode(double loss, std::vector<double> by_round, double ipr = -1) {
  json j = {{"avg_val_loss", loss}, {"avg_val_loss_by_round", by_round}};
  if (ipr >= 0) {
    j["ipr"] = ipr;
    j["upload_bytes_per_robot_per_round"] = 100;
    j["download_bytes_per_robot_per_round"] = 300;
  }
  return j;
}

json FakeRun(int seed, double local, double central, double fedavg, double fedec,
             double fedec_ipr) {
  json r;
  r["fleet_seed"] = seed;
  r["init_seed"] = seed;
  r["untrained_avg_val_loss"] = 0.7;
  r["clustering"] = {{"ari", 1.0},
                     {"eps_rules", json::array({{{"rule", "gap"},
                                                 {"eps", 0.2},
                                                 {"clusters", 3},
                                                 {"noise_robots", 0},
                                                 {"ari", 1.0}}})}};
  r["modes"] = {{"local", Mode(local, {0.6, local})},
                {"central", Mode(central, {0.5, central})},
                {"fedavg", Mode(fedavg, {0.6, fedavg}, 0.2)},
                {"fedec", Mode(fedec, {0.5, fedec}, fedec_ipr)}};
  return r;
}

TEST(SeedSummary, MeanAndSampleStd) {
  const MeanStd m = MeanAndStd({1, 2, 3, 4});
  EXPECT_EQ(m.n, 4);
  EXPECT_NEAR(m.mean, 2.5, 1e-12);
  EXPECT_NEAR(m.std, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_EQ(MeanAndStd({7}).std, 0.0);
  EXPECT_EQ(MeanAndStd({}).n, 0);
}

TEST(SeedSummary, ClaimsOnTheMeanBeyondOneStdAndPerRun) {
  // Fed-EC is clearly below Local; FedAvg overlaps Fed-EC; Central beats Fed-EC in 2 of 3.
  const std::vector<json> runs = {FakeRun(1, 0.60, 0.20, 0.30, 0.21, 0.9),
                                  FakeRun(2, 0.62, 0.22, 0.20, 0.30, 0.8),
                                  FakeRun(3, 0.61, 0.30, 0.25, 0.25, 1.0)};
  auto s = SummarizeSeeds(runs);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->modes.size(), 4u);
  EXPECT_NEAR(s->modes[0].avg_val_loss.mean, 0.61, 1e-12);
  ASSERT_EQ(s->modes[3].by_round.size(), 2u);
  EXPECT_NEAR(s->modes[3].by_round[0].mean, 0.5, 1e-12);
  ASSERT_EQ(s->claims.size(), 4u);
  EXPECT_EQ(s->claims[0].claim, "Central <= Fed-EC");
  EXPECT_EQ(s->claims[0].runs_holding, 2);
  EXPECT_FALSE(s->claims[0].beyond_one_std);
  EXPECT_EQ(s->claims[1].claim, "Fed-EC < Local");
  EXPECT_TRUE(s->claims[1].on_mean);
  EXPECT_TRUE(s->claims[1].beyond_one_std);
  EXPECT_EQ(s->claims[1].runs_holding, 3);
  EXPECT_EQ(s->claims[2].claim, "Fed-EC < FedAvg");
  EXPECT_FALSE(s->claims[2].beyond_one_std);
  EXPECT_EQ(s->claims[2].runs_holding, 1);
  EXPECT_TRUE(s->claims[3].beyond_one_std);  // IPR 0.9 +- 0.1 against 0.2 +- 0.
  const std::string md = SeedSummaryMarkdown(*s, runs);
  EXPECT_NE(md.find("| Fed-EC < Local | yes | yes | 3 of 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("0.200 / 3 / 0 / 1.00"), std::string::npos) << md;
}

TEST(SeedSummary, RefusesARunWithoutTheFourModes) {
  json r = FakeRun(1, 0.6, 0.2, 0.3, 0.2, 1);
  r["modes"].erase("fedavg");
  auto s = SummarizeSeeds({r});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("fedavg"), std::string::npos);
  EXPECT_FALSE(SummarizeSeeds({}).ok());
}

}  // namespace
}  // namespace fedec::experiment
