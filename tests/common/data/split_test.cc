#include "common/data/split.h"

#include <algorithm>

#include "gtest/gtest.h"

namespace fedec::data {
namespace {

std::vector<std::string> Keys(int n) {
  std::vector<std::string> keys;
  for (int i = 0; i < n; ++i) keys.push_back("color/" + std::to_string(100000 + i) + ".png");
  return keys;
}

TEST(Split, IsDeterministicAndPartitionsTheRows) {
  SplitIndices a = SplitByKey(Keys(1000), 0.2, 42);
  SplitIndices b = SplitByKey(Keys(1000), 0.2, 42);
  EXPECT_EQ(a.train, b.train);
  EXPECT_EQ(a.validation, b.validation);
  EXPECT_EQ(a.train.size() + a.validation.size(), 1000u);
  EXPECT_NEAR(static_cast<double>(a.validation.size()), 200.0, 45.0);
}

TEST(Split, ARowKeepsItsSideWhenTheDatasetGrows) {
  SplitIndices small = SplitByKey(Keys(300), 0.2, 1);
  SplitIndices large = SplitByKey(Keys(900), 0.2, 1);
  for (size_t i : small.validation) {
    EXPECT_TRUE(std::binary_search(large.validation.begin(), large.validation.end(), i));
  }
}

TEST(Split, SeedChangesTheSplit) {
  EXPECT_NE(SplitByKey(Keys(100), 0.3, 1).validation, SplitByKey(Keys(100), 0.3, 2).validation);
}

TEST(Split, TinyDatasetsGetOneRowOnEachSide) {
  SplitIndices s = SplitByKey(Keys(2), 0.01, 3);
  EXPECT_EQ(s.train.size(), 1u);
  EXPECT_EQ(s.validation.size(), 1u);
}

}  // namespace
}  // namespace fedec::data
