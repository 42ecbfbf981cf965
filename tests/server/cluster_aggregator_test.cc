#include "server/cluster_aggregator.h"

#include <cmath>
#include <cstring>
#include <random>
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
  // FLOAT_EQ (4 ulp) suffices on every CPU: each median is one double sum and halving (both).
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

namespace fedec::server {
namespace {

// Three tensors, the first two longer than one slice, of a random model.
tensor::ModelState RandomModel(uint32_t seed, float spread) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-spread, spread);
  tensor::ModelState m;
  for (int64_t n : {3 * kSliceElements + 17, kSliceElements + 5, int64_t{3}}) {
    // The name built with += : GCC 12 warns falsely (-Wrestrict) on "t" + std::to_string.
    std::string name = "t";
    name += std::to_string(n);
    tensor::NamedTensor t{name, {n}, std::vector<float>(n), true};
    for (float& v : t.values) v = u(rng);
    m.tensors.push_back(std::move(t));
  }
  return m;
}

// The means of two clusters over a window of 9 models (alternating clusters), added on
// `threads` threads, with clipping on (the step of every model is scaled).
std::vector<tensor::ModelState> MeansOn(int threads) {
  AggregationOptions options;
  options.clip_delta_l2_norm = 50;
  const tensor::ModelState base = RandomModel(1, 0.1f);
  ClusterAggregator a(base, options), b(base, options);
  std::vector<tensor::ModelState> models;
  for (uint32_t i = 0; i < 9; ++i) models.push_back(RandomModel(100 + i, 1.0f));
  std::vector<MeanInput> inputs;
  for (size_t i = 0; i < models.size(); ++i) {
    inputs.push_back({i % 2 ? &b : &a, &models[i], 100.0 + 37.0 * static_cast<double>(i)});
  }
  for (const Status& s : AccumulateMeans(inputs, threads)) EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(a.count(), 5);
  EXPECT_EQ(a.clipped_count(), 5);
  return {*a.Result(), *b.Result()};
}

bool SameBits(const tensor::ModelState& x, const tensor::ModelState& y) {
  for (size_t t = 0; t < x.tensors.size(); ++t) {
    const auto& a = x.tensors[t].values;
    const auto& b = y.tensors[t].values;
    if (a.size() != b.size() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

// Exact comparison, and why it holds on every x86-64 CPU and build: both sides run in
// this process, so on the same CPU with the same instructions; each coordinate's sum is
// computed by one call of the same loop over the same fixed slice (kSliceElements,
// independent of the thread count), adding the models in the window's order. Nothing
// about the sum depends on which thread ran the slice or when.
TEST(ClusterAggregator, ParallelMeanGivesTheSameBitsForAnyThreadCountAndRun) {
  const std::vector<tensor::ModelState> one = MeansOn(1);
  for (int threads : {1, 2, 3, 8}) {
    const std::vector<tensor::ModelState> other = MeansOn(threads);
    EXPECT_TRUE(SameBits(one[0], other[0])) << threads << " threads, cluster a";
    EXPECT_TRUE(SameBits(one[1], other[1])) << threads << " threads, cluster b";
  }
}

TEST(ClusterAggregator, ParallelMeanIsTheWeightedMeanOfTheClippedModels) {
  // Cluster a = models 0, 2, 4, 6, 8; checked against a direct double computation on a
  // few coordinates. Each side rounds a sum of 5 double products to float: they agree
  // to float rounding (relative 2^-24) plus the double sums' (5 terms, ~5 * 2^-53).
  const std::vector<tensor::ModelState> means = MeansOn(2);
  const tensor::ModelState base = RandomModel(1, 0.1f);
  std::vector<tensor::ModelState> models;
  for (uint32_t i = 0; i < 9; ++i) models.push_back(RandomModel(100 + i, 1.0f));
  for (size_t coord : {size_t{0}, size_t{kSliceElements}, size_t{3 * kSliceElements + 16}}) {
    double sum = 0, weights = 0;
    for (size_t i = 0; i < 9; i += 2) {
      double norm2 = 0;
      for (size_t t = 0; t < base.tensors.size(); ++t) {
        for (size_t k = 0; k < base.tensors[t].values.size(); ++k) {
          const double d = double{models[i].tensors[t].values[k]} - base.tensors[t].values[k];
          norm2 += d * d;
        }
      }
      const double scale = std::min(1.0, 50 / std::sqrt(norm2));
      const double w = 100.0 + 37.0 * static_cast<double>(i);
      const double ref = base.tensors[0].values[coord];
      sum += w * (ref + scale * (models[i].tensors[0].values[coord] - ref));
      weights += w;
    }
    const float expected = static_cast<float>(sum / weights);
    EXPECT_NEAR(means[0].tensors[0].values[coord], expected, 4e-7 * std::abs(expected) + 1e-9)
        << "coordinate " << coord;
  }
}

}  // namespace
}  // namespace fedec::server
