#include "common/fl/eps_gap.h"

#include <cmath>
#include <vector>

#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/fl/environment_points.h"

namespace fedec::fl {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Distances here are sums of a few small integers' squares, exact in double; the tolerance
// only covers the square root's last bit.
constexpr double kTol = 1e-12;

PointMatrix Line(const std::vector<float>& x) {
  return {x.data(), static_cast<int64_t>(x.size()), 1};
}

TEST(EpsGap, MinPtsTwoTreeIsSingleLinkage) {
  const std::vector<float> x = {0, 1, 3, 10};
  auto edges = MutualReachabilityTreeEdges(Line(x), 2);
  ASSERT_TRUE(edges.ok()) << edges.status();
  std::sort(edges->begin(), edges->end());
  EXPECT_THAT(*edges, ElementsAre(DoubleNear(1, kTol), DoubleNear(2, kTol), DoubleNear(7, kTol)));
}

TEST(EpsGap, MinPtsThreeUsesCoreDistances) {
  // Core distances (3rd nearest counting itself): 3, 2, 3, 9. The tree of
  // max(core(a), core(b), |a - b|) has edges 3, 3 (0-1, 1-3 or 0-3) and 9 (to 10).
  const std::vector<float> x = {0, 1, 3, 10};
  auto edges = MutualReachabilityTreeEdges(Line(x), 3);
  ASSERT_TRUE(edges.ok()) << edges.status();
  std::sort(edges->begin(), edges->end());
  EXPECT_THAT(*edges, ElementsAre(DoubleNear(3, kTol), DoubleNear(3, kTol), DoubleNear(9, kTol)));
}

TEST(EpsGap, EpsSitsInTheMiddleOfTheLargestJumpOnALogScale) {
  // Edges 1, 1, 2, 8, 1: the largest ratio is 8 / 2 = 4 (against 2 / 1).
  const std::vector<float> x = {0, 1, 2, 4, 12, 13};
  auto choice = ChooseEpsByGap(Line(x), 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_NEAR(choice->gap_ratio, 4.0, kTol);
  EXPECT_NEAR(choice->eps, 4.0, kTol);  // sqrt(2 * 8).
  EXPECT_EQ(choice->gap_index, 3);
}

TEST(EpsGap, NoJumpMeansOneClusterOfEveryPoint) {
  const std::vector<float> x = {0, 1, 2, 3, 4.5};  // Ratio 1.5 < kMinGapRatio.
  auto choice = ChooseEpsByGap(Line(x), 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_EQ(choice->gap_index, -1);
  EXPECT_NEAR(choice->eps, 1.5 * (1 + kEpsSlack), kTol);
  auto dbscan = Dbscan(Line(x), {choice->eps, 2, 1});
  ASSERT_TRUE(dbscan.ok());
  EXPECT_EQ(dbscan->num_clusters, 1);
  EXPECT_EQ(dbscan->noise_points, 0);
}

TEST(EpsGap, RecoversSeparatedEnvironmentsWithAnOuterRobotEach) {
  const EnvironmentPoints fleet = ThreeEnvironmentsWithAnOuterRobotEach();
  auto choice = ChooseEpsByGap(fleet.View(), 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  ExpectRecoversEnvironments(fleet, choice->eps);
}

TEST(EpsGap, ErrorsNameTheBadValue) {
  const std::vector<float> one = {1};
  EXPECT_THAT(ChooseEpsByGap(Line(one), 1).status().message(), HasSubstr("1 point(s)"));
  const std::vector<float> x = {0, 1, 2};
  EXPECT_THAT(MutualReachabilityTreeEdges(Line(x), 4).status().message(),
              HasSubstr("min_pts = 4"));
  const std::vector<float> same = {2, 2, 2};
  EXPECT_THAT(ChooseEpsByGap(Line(same), 2).status().message(), HasSubstr("coincide"));
  std::vector<float> many(static_cast<size_t>(kGapRuleMaxPoints + 1), 0.0f);
  for (size_t i = 0; i < many.size(); ++i) many[i] = static_cast<float>(i);
  EXPECT_THAT(MutualReachabilityTreeEdges(Line(many), 2).status().message(),
              HasSubstr("1025 points"));
  std::vector<float> nan = {0, std::nanf("")};
  EXPECT_FALSE(ChooseEpsByGap(Line(nan), 2).ok());
}

}  // namespace
}  // namespace fedec::fl
