#include "tools/experiment/cfl_partition.h"

#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/experiment/clustered_fl_run.h"

namespace fedec::experiment {
namespace {

using ::testing::ElementsAre;

TEST(CflPartition, BipartitionSeparatesTwoUpdateDirections) {
  const std::vector<std::vector<float>> updates = {
      {1, 0, 0}, {0, 1, 0.1f}, {0.9f, 0.1f, 0}, {0.1f, 0.9f, 0}, {1, 0.05f, 0}};
  auto halves = Bipartition(CosineSimilarities(updates));
  ASSERT_TRUE(halves.ok()) << halves.status();
  EXPECT_THAT((*halves)[0], ElementsAre(0, 2, 4));
  EXPECT_THAT((*halves)[1], ElementsAre(1, 3));
}

TEST(CflPartition, BipartitionOfTwoPointsAndErrors) {
  auto two = Bipartition({{1, 0.5}, {0.5, 1}});
  ASSERT_TRUE(two.ok());
  EXPECT_THAT((*two)[0], ElementsAre(0));
  EXPECT_THAT((*two)[1], ElementsAre(1));
  EXPECT_FALSE(Bipartition({{1}}).ok());
  EXPECT_FALSE(Bipartition({{1, 0}, {0}}).ok());
}

TEST(CflPartition, CosineSimilarityOfOppositeAndZeroUpdates) {
  auto s = CosineSimilarities({{3, 4}, {-6, -8}, {0, 0}});
  EXPECT_NEAR(s[0][1], -1.0, 1e-12);
  EXPECT_EQ(s[0][2], 0.0);  // Defined as 0 against a zero update, no division.
  EXPECT_EQ(s[2][2], 1.0);
}

TEST(CflPartition, NormsAndTheSplitTest) {
  // Opposite updates cancel: the mean vanishes while each robot pulls with norm 5.
  const UpdateNorms opposite = ComputeUpdateNorms({{3, 4}, {-3, -4}, {3, 4}, {-3, -4}});
  EXPECT_NEAR(opposite.mean_update_norm, 0.0, 1e-12);
  EXPECT_NEAR(opposite.max_update_norm, 5.0, 1e-12);
  EXPECT_TRUE(ShouldSplit(opposite, 4, 0.25, 2));
  EXPECT_FALSE(ShouldSplit(opposite, 2, 0.25, 2));  // Too few robots to split.
  // Agreeing updates: the mean is as large as the updates.
  const UpdateNorms agree = ComputeUpdateNorms({{3, 4}, {3, 4}, {3, 4}});
  EXPECT_NEAR(agree.mean_update_norm, 5.0, 1e-12);
  EXPECT_FALSE(ShouldSplit(agree, 3, 0.25, 2));
  EXPECT_FALSE(ShouldSplit(ComputeUpdateNorms({{0, 0}, {0, 0}, {0, 0}}), 3, 0.25, 2));
}

TEST(Ifca, LowestLossIndexTiesGoToTheLowest) {
  EXPECT_EQ(LowestLossIndex({0.5, 0.2, 0.2, 0.9}), 1);
  EXPECT_EQ(LowestLossIndex({0.3}), 0);
}

}  // namespace
}  // namespace fedec::experiment
