#include "server/fed_ec_round.h"

#include <cmath>
#include <limits>
#include <set>

#include "fmt/format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/server_config.h"
#include "server/server_daemon.h"

namespace fedec::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

tensor::ModelState ModelOf(float value) {
  tensor::ModelState m;
  m.tensors.push_back({"w", {2}, {value, value}, true});
  return m;
}

// Robots in three tight groups (at 0, 10 and 20 on the first axis) and one far outlier.
class FedEcRoundTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.embedding_limits.dim = 4;
    options_.eps = 1.0;
    options_.min_pts = 2;
    const float centers[] = {0, 0, 10, 10, 20, 20, 100};
    for (int i = 0; i < 7; ++i) {
      robots_.push_back({fmt::format("r{}", i),
                         {centers[i] + 0.1f * (i % 2) + 1.0f, 1, 1, 1},
                         100 * (i + 1)});
      values_.push_back(static_cast<float>(i));
    }
  }
  ModelLoader Loader() {
    return [this](size_t i) -> StatusOr<LoadedModel> {
      loaded_.insert(i);
      return LoadedModel{ModelOf(values_[i]), std::make_shared<const tensor::ModelState>(ModelOf(0))};
    };
  }
  FedEcOptions options_;
  std::vector<RobotRoundInput> robots_;
  std::vector<float> values_;
  std::set<size_t> loaded_;
};

TEST_F(FedEcRoundTest, ClustersByEmbeddingAndAveragesWeightedBySamples) {
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->clusters.size(), 3u);
  EXPECT_THAT(r->clusters[0].members, ElementsAre("r0", "r1"));
  EXPECT_THAT(r->clusters[1].members, ElementsAre("r2", "r3"));
  // FLOAT_EQ (4 ulp) on every CPU: integer values and weights, exact sums, one division (both).
  // Cluster 0: (0 * 100 + 1 * 200) / 300.
  EXPECT_FLOAT_EQ(r->clusters[0].model.tensors[0].values[0], 200.0f / 300.0f);
  // Cluster 2: (4 * 500 + 5 * 600) / 1100.
  EXPECT_FLOAT_EQ(r->clusters[2].model.tensors[0].values[1], 5000.0f / 1100.0f);
  EXPECT_EQ(r->clusters[2].total_samples, 1100);
  EXPECT_EQ(r->robots[6].cluster, kNoCluster) << "the outlier is noise";
  EXPECT_TRUE(r->robots[6].rejection.ok()) << "noise is an outcome, not a rejection";
  EXPECT_EQ(loaded_.count(6), 0u) << "a noise robot's model is never loaded";
}

TEST_F(FedEcRoundTest, NanUpdateIsRejectedAndNeverAveraged) {
  values_[1] = std::numeric_limits<float>::quiet_NaN();
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->robots[1].cluster, kNoCluster);
  EXPECT_THAT(std::string(r->robots[1].rejection.message()), HasSubstr("r1"));
  ASSERT_EQ(r->clusters[0].members.size(), 1u);
  EXPECT_FLOAT_EQ(r->clusters[0].model.tensors[0].values[0], 0.0f);
  EXPECT_FALSE(std::isnan(r->clusters[0].model.tensors[0].values[0]));
}

TEST_F(FedEcRoundTest, InvalidEmbeddingsAreRejectedBeforeClustering) {
  robots_[2].embedding = {0, 0, 0, 0};
  robots_[3].embedding[0] = std::numeric_limits<float>::infinity();
  robots_[4].num_samples = 1'000'000'000;
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  for (int i : {2, 3, 4}) {
    EXPECT_FALSE(r->robots[i].rejection.ok()) << i;
    EXPECT_EQ(loaded_.count(i), 0u) << i;
  }
  EXPECT_THAT(std::string(r->robots[4].rejection.message()), HasSubstr("1000000000"));
  EXPECT_EQ(r->clusters.size(), 1u) << "r5 alone is noise now; r0+r1 remain";
}

TEST_F(FedEcRoundTest, SingleClusterIsFedAvg) {
  options_.single_cluster = true;
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->clusters.size(), 1u);
  EXPECT_EQ(r->clusters[0].members.size(), 7u);
  double num = 0, den = 0;
  for (int i = 0; i < 7; ++i) {
    num += values_[i] * robots_[i].num_samples;
    den += robots_[i].num_samples;
  }
  EXPECT_NEAR(r->clusters[0].model.tensors[0].values[0], num / den, 1e-5);
  std::vector<float> far = {500, 0, 0, 0};
  EXPECT_EQ(*JoinLabel(r->clustering, far), 0) << "FedAvg hands everyone its model";
}

TEST_F(FedEcRoundTest, AutoEpsSeparatesTheGroups) {
  options_.eps.reset();
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->clustering.eps, 0.0);
  EXPECT_EQ(r->robots[0].cluster, r->robots[1].cluster);
  EXPECT_NE(r->robots[0].cluster, r->robots[2].cluster);
  EXPECT_NE(r->robots[2].cluster, r->robots[4].cluster);
}

TEST_F(FedEcRoundTest, LoaderErrorFailsTheWholeRound) {
  ModelLoader failing = [](size_t i) -> StatusOr<LoadedModel> {
    if (i == 3) return DataLossError("blob r3.bin: sha256 mismatch");
    return LoadedModel{ModelOf(1), std::make_shared<const tensor::ModelState>(ModelOf(0))};
  };
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, failing, options_);
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
}

TEST_F(FedEcRoundTest, JoiningRobotGetsTheClusterOfItsNearestCorePoint) {
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  std::vector<float> near_second = {11.3f, 1, 1, 1}, near_third = {21.0f, 1, 1, 1};
  std::vector<float> far = {50.0f, 1, 1, 1}, short_one = {1, 1};
  EXPECT_EQ(*JoinLabel(r->clustering, near_second), r->robots[2].cluster);
  EXPECT_EQ(*JoinLabel(r->clustering, near_third), r->robots[4].cluster);
  EXPECT_EQ(*JoinLabel(r->clustering, far), kNoCluster);
  EXPECT_EQ(JoinLabel(r->clustering, short_one).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(FedEcRoundTest, JoinerBeyondEpsJoinsWithinHalfItsClustersSeparation) {
  // Groups at 1 / 11 / 21 (spread 0.1, eps 1), the outlier robot r6 at 101.
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  const int second = r->robots[2].cluster;
  struct Case {
    float x, y;
    int label;  // -2: the second group's cluster.
    bool within_eps;
    const char* why;
  };
  const Case cases[] = {
      {11.5f, 1, -2, true, "within eps of a core point"},
      {14.0f, 1, -2, false, "2.9 from the group, half its separation from the others is 4.95"},
      {16.0f, 1, -2, false, "4.9 from the second group, 5.0 from the third"},
      {16.0f, 5, kNoCluster, false, "off to the side between two groups: 6.3 from both"},
      {-5.0f, 1, kNoCluster, false, "6 from the first group: beyond half its separation"},
      {95.0f, 1, kNoCluster, false, "nearest robot is the noise robot r6"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.why);
    std::vector<float> e = {c.x, c.y, 1, 1};
    StatusOr<JoinDecision> d = DecideJoin(r->clustering, e);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->label, c.label == -2 ? second : c.label);
    EXPECT_EQ(d->within_eps, c.within_eps);
    EXPECT_DOUBLE_EQ(d->eps, 1.0);
  }
  StatusOr<JoinDecision> d = DecideJoin(r->clustering, std::vector<float>{14.0f, 1, 1, 1});
  EXPECT_NEAR(d->nearest_distance, 2.9, 1e-5);
  EXPECT_NEAR(d->join_radius, 4.95, 1e-5);
}

TEST_F(FedEcRoundTest, WithOneClusterAJoinerBeyondEpsIsNoise) {
  robots_.resize(2);  // Only the first group.
  robots_.push_back({"far", {60, 1, 1, 1}, 100});
  values_.resize(3);
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*JoinLabel(r->clustering, std::vector<float>{3.0f, 1, 1, 1}), kNoCluster);
  EXPECT_EQ(*JoinLabel(r->clustering, std::vector<float>{1.5f, 1, 1, 1}), r->robots[0].cluster);
}

TEST_F(FedEcRoundTest, MedianRuleKeepsAPoisonedRobotFromMovingItsCluster) {
  options_.single_cluster = true;
  values_[6] = 1e4;  // The outlier robot, now in the one cluster, sends a huge model.
  StatusOr<FedEcRoundResult> mean = RunFedEcRound(robots_, Loader(), options_);
  options_.aggregation = AggregationRule::kMedian;
  StatusOr<FedEcRoundResult> median = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(mean.ok() && median.ok());
  EXPECT_GT(mean->clusters[0].model.tensors[0].values[0], 1000) << "weighted by 700 samples";
  // Unweighted median of {0, 1, 2, 3, 4, 5, 1e4}.
  EXPECT_FLOAT_EQ(median->clusters[0].model.tensors[0].values[0], 3.0f);
  EXPECT_EQ(median->clusters[0].members.size(), 7u);
}

TEST_F(FedEcRoundTest, TrimmedMeanRuleCutsEachEndOfACluster) {
  options_.single_cluster = true;
  options_.aggregation = AggregationRule::kTrimmedMean;
  options_.trim_fraction = 0.15;  // floor(0.15 * 7) = 1 cut at each end: {1..5}.
  StatusOr<FedEcRoundResult> r = RunFedEcRound(robots_, Loader(), options_);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FLOAT_EQ(r->clusters[0].model.tensors[0].values[0], 3.0f);
  options_.trim_fraction = 0.5;
  EXPECT_EQ(RunFedEcRound(robots_, Loader(), options_).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(FedEcRound, EmptyRoundIsAnError) {
  EXPECT_EQ(RunFedEcRound({}, nullptr, FedEcOptions{}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fedec::server

namespace fedec::server {
namespace {

// Three environments of three robots at 0, 10 and 20, one robot of each 0.5 out (its
// nearest neighbour 0.4 away, the others' 0.1): the knee rule's eps sits at the tight
// pairs' 0.1 and leaves the outer robots as noise; the gap rule cuts between 0.4 and 9.5.
TEST(EpsRule, GapRuleKeepsTheOuterRobotOfEachEnvironment) {
  std::vector<RobotRoundInput> robots;
  const float offsets[] = {0, 0.1f, 0.5f};
  for (int env = 0; env < 3; ++env) {
    for (int k = 0; k < 3; ++k) {
      robots.push_back({fmt::format("r{}{}", env, k), {10.0f * env + offsets[k], 1, 1, 1}, 100});
    }
  }
  FedEcOptions options;
  options.embedding_limits.dim = 4;
  std::vector<Status> rejections;
  options.eps_rule = EpsRule::kKnee;
  StatusOr<RoundClustering> knee = ClusterRobots(robots, options, &rejections);
  ASSERT_TRUE(knee.ok()) << knee.status();
  EXPECT_EQ(knee->dbscan.noise_points, 3);
  options.eps_rule = EpsRule::kGap;
  StatusOr<RoundClustering> gap = ClusterRobots(robots, options, &rejections);
  ASSERT_TRUE(gap.ok()) << gap.status();
  EXPECT_EQ(gap->dbscan.noise_points, 0);
  EXPECT_EQ(gap->dbscan.num_clusters, 3);
  EXPECT_NEAR(gap->eps, std::sqrt(0.4 * 9.5), 1e-5);
  options.eps_rule = EpsRule::kSilhouette;
  StatusOr<RoundClustering> silhouette = ClusterRobots(robots, options, &rejections);
  ASSERT_TRUE(silhouette.ok()) << silhouette.status();
  EXPECT_EQ(silhouette->dbscan.noise_points, 0);
  EXPECT_EQ(silhouette->dbscan.num_clusters, 3);
  EXPECT_NEAR(silhouette->eps, std::sqrt(0.4 * 9.5), 1e-5);
}

// A server config's eps = "silhouette" reaches the Fed-EC round as its rule.
TEST(EpsRule, SilhouetteIsSelectedByTheConfigKey) {
  ServerConfig config;
  config.eps = "silhouette";
  StatusOr<FederationOptions> options = FederationOptionsFor(config);
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_EQ(options->fed_ec.eps_rule, EpsRule::kSilhouette);
  EXPECT_FALSE(options->fed_ec.eps.has_value());
}

}  // namespace
}  // namespace fedec::server
