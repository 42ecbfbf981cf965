#include "server/cluster_aggregator.h"

#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using ::testing::HasSubstr;

tensor::ModelState ModelOf(std::vector<float> values) {
  tensor::ModelState m;
  const int64_t n = static_cast<int64_t>(values.size());
  m.tensors.push_back({"w", {n}, std::move(values), true});
  return m;
}

// Five honest robots near 1.0 and one poisoned one far away, as the robust rules see them.
StatusOr<tensor::ModelState> Aggregate(const AggregationOptions& options, float poison) {
  ClusterAggregator agg(ModelOf({0, 0}), options);
  const float honest[] = {0.9f, 1.0f, 1.0f, 1.1f, 1.2f};
  for (float v : honest) {
    Status s = agg.Add(ModelOf({v, -v}), 100);
    if (!s.ok()) return s;
  }
  if (Status s = agg.Add(ModelOf({poison, -poison}), 1e6); !s.ok()) return s;
  return agg.Result();
}

TEST(ClusterAggregator, ParsesTheConfigNamesAndRefusesOthers) {
  EXPECT_EQ(*ParseAggregationRule("mean"), AggregationRule::kMean);
  EXPECT_EQ(*ParseAggregationRule("median"), AggregationRule::kMedian);
  EXPECT_EQ(*ParseAggregationRule("trimmed_mean"), AggregationRule::kTrimmedMean);
  EXPECT_THAT(std::string(ParseAggregationRule("krum").status().message()), HasSubstr("krum"));
  for (auto rule : {AggregationRule::kMean, AggregationRule::kMedian,
                    AggregationRule::kTrimmedMean}) {
    EXPECT_EQ(*ParseAggregationRule(AggregationRuleName(rule)), rule);
  }
}

TEST(ClusterAggregator, MeanIsWeightedBySamplesAndFollowsThePoison) {
  StatusOr<tensor::ModelState> m = Aggregate({AggregationRule::kMean, 0.1, 0}, 1000);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_GT(m->tensors[0].values[0], 900) << "1e6 samples claimed dominate the mean";
}

TEST(ClusterAggregator, MedianIgnoresOnePoisonedRobotAndItsSampleCount) {
  StatusOr<tensor::ModelState> m = Aggregate({AggregationRule::kMedian, 0.1, 0}, 1000);
  ASSERT_TRUE(m.ok()) << m.status();
  // Sorted {0.9, 1.0, 1.0, 1.1, 1.2, 1000}: the middle two are 1.0 and 1.1.
  EXPECT_FLOAT_EQ(m->tensors[0].values[0], 1.05f);
  EXPECT_FLOAT_EQ(m->tensors[0].values[1], -1.05f);
}

TEST(ClusterAggregator, TrimmedMeanCutsTheExtremesOfEachCoordinate) {
  // 6 models, trim 0.2: one cut at each end of {-1000, 0.9, 1.0, 1.0, 1.1, 1.2}.
  StatusOr<tensor::ModelState> m = Aggregate({AggregationRule::kTrimmedMean, 0.2, 0}, -1000);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_FLOAT_EQ(m->tensors[0].values[0], (0.9f + 1.0f + 1.0f + 1.1f) / 4);
  EXPECT_FLOAT_EQ(m->tensors[0].values[1], -m->tensors[0].values[0]) << "per coordinate";
  // Trim 0.1 of 6 cuts nothing: the unweighted mean, poison included.
  m = Aggregate({AggregationRule::kTrimmedMean, 0.1, 0}, -1000);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->tensors[0].values[0], (5.2 - 1000) / 6, 1e-3);
}

TEST(ClusterAggregator, ClippingAppliesBeforeTheRobustRules) {
  // Clip to norm sqrt(2) around the origin: the poison (1000, -1000) becomes (1, -1).
  StatusOr<tensor::ModelState> m =
      Aggregate({AggregationRule::kTrimmedMean, 0.0, std::sqrt(2.0)}, 1000);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_NEAR(m->tensors[0].values[0], (0.9 + 1.0 + 1.0 + 1.0 + 1.0 + 1.0) / 6, 1e-6)
      << "1.1 and 1.2 have norm > sqrt(2) too and are clipped to 1";
}

TEST(ClusterAggregator, RefusesAnotherLayoutOrABadWeightAndAddsNothing) {
  for (auto rule : {AggregationRule::kMean, AggregationRule::kMedian}) {
    ClusterAggregator agg(ModelOf({0, 0}), {rule, 0.1, 0});
    EXPECT_EQ(agg.Add(ModelOf({1, 2, 3}), 1).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(agg.Add(ModelOf({1, 2}), 0).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(agg.count(), 0);
    EXPECT_EQ(agg.Result().status().code(), StatusCode::kFailedPrecondition);
  }
}

TEST(ClusterAggregator, MemoryBoundIsTheAccumulatorOrEveryModel) {
  EXPECT_EQ(AggregationMemoryBytes(AggregationRule::kMean, 9, 1000), 2000);
  EXPECT_EQ(AggregationMemoryBytes(AggregationRule::kMedian, 9, 1000), 10000);
}

}  // namespace
}  // namespace fedec::server
