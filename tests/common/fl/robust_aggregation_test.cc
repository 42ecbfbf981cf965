#include "common/fl/robust_aggregation.h"

#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::fl {
namespace {

using ::testing::ElementsAre;
using ::testing::FloatEq;
using ::testing::HasSubstr;
using tensor::ModelState;

ModelState Model(float a, float b) {
  ModelState m;
  m.tensors.push_back({"w", {2}, {a, b}, true});
  return m;
}

std::vector<const ModelState*> Pointers(const std::vector<ModelState>& models) {
  std::vector<const ModelState*> out;
  for (const ModelState& m : models) out.push_back(&m);
  return out;
}

TEST(CoordinateWiseMedian, IgnoresAMinorityOfHugeUpdates) {
  std::vector<ModelState> models = {Model(1, -1), Model(2, -2), Model(1e6f, 1e6f),
                                    Model(3, -3), Model(-1e6f, 5)};
  StatusOr<ModelState> m = CoordinateWiseMedian(Pointers(models));
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->tensors[0].values, ElementsAre(2.0f, -1.0f));
}

TEST(CoordinateWiseMedian, AveragesTheMiddlePairForEvenCounts) {
  std::vector<ModelState> models = {Model(1, 10), Model(4, 0), Model(2, 3), Model(100, 5)};
  StatusOr<ModelState> m = CoordinateWiseMedian(Pointers(models));
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->tensors[0].values, ElementsAre(3.0f, 4.0f));  // numpy.median.
}

TEST(CoordinateWiseTrimmedMean, DropsTheExtremesOnEachSide) {
  std::vector<ModelState> models = {Model(1, 0), Model(2, 0), Model(3, 0), Model(4, 0),
                                    Model(1000, 9)};
  // scipy.stats.trim_mean([1, 2, 3, 4, 1000], 0.2) = 3.0; 0.1 cuts nothing.
  EXPECT_THAT(CoordinateWiseTrimmedMean(Pointers(models), 0.2)->tensors[0].values,
              ElementsAre(3.0f, 0.0f));
  EXPECT_THAT(CoordinateWiseTrimmedMean(Pointers(models), 0.1)->tensors[0].values,
              ElementsAre(FloatEq(202.0f), FloatEq(1.8f)));
}

TEST(RobustAggregation, RejectsEmptyInputBadFractionAndMixedLayouts) {
  EXPECT_EQ(CoordinateWiseMedian({}).status().code(), StatusCode::kInvalidArgument);
  std::vector<ModelState> models = {Model(1, 2), Model(3, 4)};
  EXPECT_THAT(std::string(CoordinateWiseTrimmedMean(Pointers(models), 0.5).status().message()),
              HasSubstr("trim fraction 0.5 is not in [0, 0.5)"));
  models[1].tensors[0].shape = {1, 2};
  EXPECT_THAT(std::string(CoordinateWiseMedian(Pointers(models)).status().message()),
              HasSubstr("robust aggregation, model 1"));
}

}  // namespace
}  // namespace fedec::fl
