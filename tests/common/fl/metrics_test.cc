#include <vector>

#include "common/fl/adjusted_rand_index.h"
#include "common/fl/ipr.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::fl {
namespace {

using ::testing::DoubleNear;

double Ari(const std::vector<int>& a, const std::vector<int>& b) {
  return AdjustedRandIndex(a, b).value();
}

TEST(AdjustedRandIndex, MatchesScikitLearnOnKnownCases) {
  // Values printed by sklearn 1.2.1 adjusted_rand_score.
  EXPECT_EQ(Ari({0, 0, 1, 1}, {1, 1, 0, 0}), 1.0);         // Relabelled: identical.
  EXPECT_THAT(Ari({0, 0, 1, 2}, {0, 0, 1, 1}), DoubleNear(0.5714285714285714, 1e-15));
  EXPECT_THAT(Ari({0, 0, 1, 1}, {0, 1, 0, 1}), DoubleNear(-0.5, 1e-15));
  EXPECT_THAT(Ari({0, 0, 0, 1, 1, 1, 2, 2, 2, -1, -1}, {0, 0, 0, 1, 1, -1, 2, 2, 2, -1, 3}),
              DoubleNear(0.7349397590361446, 1e-15));
  EXPECT_EQ(Ari({}, {}), 1.0);
  EXPECT_EQ(Ari({3, 3, 3}, {1, 1, 1}), 1.0);
  EXPECT_EQ(Ari({0, 1, 2}, {5, 6, 7}), 1.0);  // All singletons on both sides.
  EXPECT_EQ(Ari({0, 0, 0}, {0, 1, 2}), 0.0);
}

TEST(AdjustedRandIndex, StaysExactForLargeLabellings) {
  std::vector<int> a(200000), b(200000);
  for (int i = 0; i < 200000; ++i) {
    a[i] = i % 5;
    b[i] = i % 5 == 4 && i % 2 == 0 ? 3 : i % 5;
  }
  EXPECT_EQ(Ari(a, a), 1.0);
  EXPECT_THAT(Ari(a, b), DoubleNear(0.8192737116334997, 1e-13));  // sklearn 1.2.1.
}

TEST(AdjustedRandIndex, RejectsDifferentLengths) {
  std::vector<int> a = {0, 1}, b = {0};
  EXPECT_EQ(AdjustedRandIndex(a, b).status().code(), StatusCode::kInvalidArgument);
}

TEST(IncentivizedParticipationRate, CountsRobotsWhoseFlModelHasLowerLoss) {
  std::vector<RobotLosses> fleet = {
      {0.10, 0.20}, {0.30, 0.20}, {0.15, 0.15}, {0.05, 0.50}, {std::nan(""), 0.2}};
  // DOUBLE_EQ holds on every CPU: 2 robots of 5, one division of exact integers.
  EXPECT_DOUBLE_EQ(IncentivizedParticipationRate(fleet).value(), 2.0 / 5.0);
  EXPECT_EQ(IncentivizedParticipationRate({}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fedec::fl
