#include "common/fl/weighted_average.h"

#include <cmath>
#include <random>
#include <vector>

#include "common/fl/update_validation.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::fl {
namespace {

using ::testing::ElementsAre;
using ::testing::FloatNear;
using ::testing::HasSubstr;
using tensor::ModelState;

ModelState Model(float a, float b, float c) {
  ModelState m;
  m.tensors.push_back({"w", {2}, {a, b}, true});
  m.tensors.push_back({"bn.running_mean", {}, {c}, false});
  return m;
}

TEST(WeightedAverager, WeightsEachModelBySampleCount) {
  WeightedAverager avg(Model(0, 0, 0));
  ASSERT_TRUE(avg.Add(Model(1, 2, 3), 100).ok());
  ASSERT_TRUE(avg.Add(Model(4, 8, -3), 300).ok());
  StatusOr<ModelState> g = avg.Result();
  ASSERT_TRUE(g.ok());
  EXPECT_THAT(g->tensors[0].values, ElementsAre(3.25f, 6.5f));
  EXPECT_THAT(g->tensors[1].values, ElementsAre(-1.5f));
  EXPECT_EQ(g->tensors[1].name, "bn.running_mean");
  EXPECT_FALSE(g->tensors[1].is_parameter);
  EXPECT_EQ(avg.count(), 2);
  EXPECT_EQ(avg.total_weight(), 400);
}

TEST(WeightedAverager, StreamingMeanMatchesTheBatchMeanOfManyRobots) {
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const int robots = 300, n = 1000;
  ModelState layout;
  layout.tensors.push_back({"w", {n}, std::vector<float>(n, 0.0f), true});
  std::vector<double> expected(n, 0.0);
  double total = 0;
  WeightedAverager avg(layout);
  for (int r = 0; r < robots; ++r) {
    ModelState m = layout;
    for (float& v : m.tensors[0].values) v = 1.0f + 1e-3f * normal(rng);
    const double w = 450 + r;
    for (int i = 0; i < n; ++i) expected[i] += w * m.tensors[0].values[i];
    total += w;
    ASSERT_TRUE(avg.Add(m, w).ok());
  }
  StatusOr<ModelState> g = avg.Result();
  ASSERT_TRUE(g.ok());
  // Both sums run in double over 300 terms near 600: whether a build contracts w * v + s
  // into an FMA changes them by at most about 300 * 2^-53 relative, far below a float's
  // spacing, so after the rounding to float they differ by at most one float ulp (when
  // the double straddles a rounding boundary): the tolerance is that ulp near 1.
  const float ulp = std::nextafter(1.0f, 2.0f) - 1.0f;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(g->tensors[0].values[i], static_cast<float>(expected[i] / total), ulp) << i;
  }
}

TEST(WeightedAverager, RejectsWrongLayoutAndBadWeightWithoutAddingAnything) {
  WeightedAverager avg(Model(0, 0, 0));
  ModelState wrong = Model(1, 2, 3);
  wrong.tensors[0].shape = {1, 2};
  Status s = avg.Add(wrong, 10);
  EXPECT_THAT(std::string(s.message()), HasSubstr("tensor 0 is 'w' [1, 2]"));
  ModelState fewer = Model(1, 2, 3);
  fewer.tensors.pop_back();
  EXPECT_THAT(std::string(avg.Add(fewer, 10).message()), HasSubstr("has 1 tensors"));
  EXPECT_THAT(std::string(avg.Add(Model(1, 2, 3), 0).message()), HasSubstr("weight 0"));
  EXPECT_THAT(std::string(avg.Add(Model(1, 2, 3), std::nan("")).message()),
              HasSubstr("weight nan"));
  EXPECT_EQ(avg.count(), 0);
  EXPECT_EQ(avg.Result().status().code(), StatusCode::kFailedPrecondition);
}

TEST(WeightedAverager, ClippingBoundsEachRobotsInfluence) {
  const ModelState reference = Model(1, 1, 1);
  WeightedAverager avg(reference, /*clip_delta_l2_norm=*/0.5);
  ASSERT_TRUE(avg.Add(Model(1.3f, 1, 1), 1).ok());         // |delta| 0.3: kept as is.
  ASSERT_TRUE(avg.Add(Model(1, 1, 1 + 3000.0f), 1).ok());  // x1000 attack: clipped to 0.5.
  EXPECT_EQ(avg.clipped_count(), 1);
  StatusOr<ModelState> g = avg.Result();
  ASSERT_TRUE(g.ok());
  EXPECT_THAT(g->tensors[0].values, ElementsAre(FloatNear(1.15f, 1e-6), FloatNear(1, 1e-6)));
  EXPECT_THAT(g->tensors[1].values[0], FloatNear(1.25f, 1e-5));
  // The mean moved from the reference by at most the clip bound.
  EXPECT_LE(DeltaL2Norm(*g, reference), 0.5 + 1e-6);
}

}  // namespace
}  // namespace fedec::fl
