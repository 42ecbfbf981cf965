#include "common/tensor/model_state.h"

#include <cmath>
#include <limits>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::tensor {
namespace {

using ::testing::HasSubstr;

ModelState TwoTensors() {
  ModelState m;
  m.tensors.push_back({"conv.weight", {2, 1, 1, 2}, {1, 2, 3, 4}, true});
  m.tensors.push_back({"bn.running_mean", {2}, {0.5f, -0.5f}, false});
  return m;
}

TEST(ShapeElements, CountsAndDetectsBadShapes) {
  EXPECT_EQ(ShapeElements({}), 1);
  EXPECT_EQ(ShapeElements({64, 3, 7, 7}), 9408);
  EXPECT_EQ(ShapeElements({5, 0}), 0);
  EXPECT_EQ(ShapeElements({-1, 3}), -1);
  EXPECT_EQ(ShapeElements({1LL << 40, 1LL << 40}), -1);
  EXPECT_EQ(ShapeToString({64, 3, 7, 7}), "[64, 3, 7, 7]");
}

TEST(ModelState, CountsElementsAndFindsByName) {
  ModelState m = TwoTensors();
  EXPECT_EQ(m.TotalElements(), 6);
  EXPECT_EQ(m.ParameterElements(), 4);
  ASSERT_NE(m.Find("bn.running_mean"), nullptr);
  // Exact on every CPU: Find returns the stored value, a copy of the literal -0.5f.
  EXPECT_EQ(m.Find("bn.running_mean")->values[1], -0.5f);
  EXPECT_EQ(m.Find("nope"), nullptr);
  EXPECT_NEAR(m.L2Norm(), std::sqrt(30.5), 1e-12);
}

TEST(ModelState, WellFormedRejectsSizeMismatchAndDuplicateNames) {
  ModelState m = TwoTensors();
  EXPECT_TRUE(m.CheckWellFormed().ok());
  m.tensors[0].values.pop_back();
  EXPECT_THAT(std::string(m.CheckWellFormed().message()),
              HasSubstr("'conv.weight' of shape [2, 1, 1, 2] holds 3 values"));
  m = TwoTensors();
  m.tensors[1].name = "conv.weight";
  EXPECT_THAT(std::string(m.CheckWellFormed().message()), HasSubstr("appears twice"));
}

TEST(ModelState, SameLayoutNamesTheFirstDifference) {
  ModelState a = TwoTensors();
  ModelState b = TwoTensors();
  EXPECT_TRUE(a.CheckSameLayout(b).ok());
  b.tensors[1].shape = {3};
  EXPECT_THAT(std::string(a.CheckSameLayout(b).message()),
              HasSubstr("'bn.running_mean' has shape [3], expected [2]"));
  b = TwoTensors();
  b.tensors.pop_back();
  EXPECT_THAT(std::string(a.CheckSameLayout(b).message()),
              HasSubstr("has 1 tensors, expected 2"));
  b = TwoTensors();
  b.tensors[0].name = "fc.weight";
  EXPECT_THAT(std::string(a.CheckSameLayout(b).message()),
              HasSubstr("named 'fc.weight', expected 'conv.weight'"));
}

TEST(ModelState, FiniteCheckNamesTensorAndIndex) {
  ModelState m = TwoTensors();
  EXPECT_TRUE(m.CheckFinite().ok());
  m.tensors[0].values[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(std::string(m.CheckFinite().message()),
              HasSubstr("'conv.weight' holds nan at index 2"));
  m.tensors[0].values[2] = std::numeric_limits<float>::infinity();
  EXPECT_THAT(std::string(m.CheckFinite().message()), HasSubstr("inf at index 2"));
}

}  // namespace
}  // namespace fedec::tensor
