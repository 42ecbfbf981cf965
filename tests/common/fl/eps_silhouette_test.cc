#include "common/fl/eps_silhouette.h"

#include <cmath>
#include <vector>

#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "common/fl/eps_gap.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/fl/environment_points.h"

namespace fedec::fl {
namespace {

using ::testing::HasSubstr;

// The points here are a few decimals apart on a line: distances carry float32 rounding of
// the coordinates (relative 6e-8) into silhouettes of order 1, so 1e-6 bounds the error.
constexpr double kTol = 1e-6;

PointMatrix Line(const std::vector<float>& x) {
  return {x.data(), static_cast<int64_t>(x.size()), 1};
}

TEST(Silhouette, TwoPairsByHand) {
  const std::vector<float> x = {0, 1, 10, 11};
  // a = 1 for every point; b = 10.5, 9.5, 9.5, 10.5 (mean distance to the other pair).
  auto s = MeanSilhouette(ExactDistanceMatrix(Line(x)), {0, 0, 1, 1});
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_NEAR(*s, (2 * 9.5 / 10.5 + 2 * 8.5 / 9.5) / 4, kTol);
}

TEST(Silhouette, NoiseScoresZeroAndIsNoClusterToCompareWith) {
  // The noise point at 1000 would be the nearest "other group" of nobody anyway; at 5 it
  // would be every point's nearest one if it counted as a group.
  const std::vector<float> x = {0, 1, 10, 11, 5};
  auto s = MeanSilhouette(ExactDistanceMatrix(Line(x)), {0, 0, 1, 1, kNoise});
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_NEAR(*s, (2 * 9.5 / 10.5 + 2 * 8.5 / 9.5) / 5, kTol);
}

TEST(Silhouette, MalformedInputTable) {
  const std::vector<float> x = {0, 1, 2};
  const std::vector<double> d = ExactDistanceMatrix(Line(x));
  struct Case {
    std::vector<double> d;
    std::vector<int> labels;
    const char* message;
  } cases[] = {
      {d, {0, 0, 0}, "1 cluster(s)"},           {d, {kNoise, kNoise, kNoise}, "0 cluster(s)"},
      {d, {0, kNoise, kNoise}, "1 cluster(s)"}, {d, {0, 1}, "9 distances for 2 labels"},
      {{}, {}, "0 distances for 0 labels"},
  };
  for (const Case& c : cases) {
    EXPECT_THAT(MeanSilhouette(c.d, c.labels).status().message(), HasSubstr(c.message))
        << c.message;
  }
}

TEST(EpsSilhouette, KeepsTwoEnvironmentsApartWhenTheLargestJumpIsToAnOutlier) {
  // Tree edges 0.1 x 4, 0.8 between the environments and 98.8 to the outlier: the gap rule
  // cuts the 98.8 jump and merges the two environments; the silhouette does not.
  const std::vector<float> x = {0, 0.1f, 0.2f, 1.0f, 1.1f, 1.2f, 100};
  auto gap = ChooseEpsByGap(Line(x), 2);
  ASSERT_TRUE(gap.ok());
  auto merged = Dbscan(Line(x), {gap->eps, 2, 1});
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(merged->num_clusters, 1);

  auto choice = ChooseEpsBySilhouette(Line(x), 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_FALSE(choice->one_cluster);
  EXPECT_NEAR(choice->eps, std::sqrt(0.1 * 0.8), kTol);
  auto clusters = Dbscan(Line(x), {choice->eps, 2, 1});
  ASSERT_TRUE(clusters.ok());
  EXPECT_THAT(clusters->labels, ::testing::ElementsAre(0, 0, 0, 1, 1, 1, kNoise));
  EXPECT_GE(choice->silhouette, kMinSilhouette);
}

TEST(EpsSilhouette, AJitteredGridIsOneCluster) {
  // Nine robots on a jittered 3 x 3 grid: the best cut (two rows of three, three noise)
  // scores 0.27, below kMinSilhouette, so every robot goes into one cluster.
  const std::vector<float> xy = {0,    0,    1, 0, 2,    0,    0, 1.1f, 1,
                                 1.2f, 2.1f, 1, 0, 2.3f, 1.2f, 2, 2,    2.2f};
  const PointMatrix grid{xy.data(), 9, 2};
  auto choice = ChooseEpsBySilhouette(grid, 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_TRUE(choice->one_cluster);
  EXPECT_GT(choice->candidates, 0);
  EXPECT_NEAR(choice->eps, 1.2 * (1 + kEpsSlack), kTol);  // The longest tree edge, 0-1.1 to 0-2.3.
  auto clusters = Dbscan(grid, {choice->eps, 2, 1});
  ASSERT_TRUE(clusters.ok());
  EXPECT_EQ(clusters->num_clusters, 1);
  EXPECT_EQ(clusters->noise_points, 0);
}

TEST(EpsSilhouette, RecoversSeparatedEnvironmentsWithAnOuterRobotEach) {
  const EnvironmentPoints fleet = ThreeEnvironmentsWithAnOuterRobotEach();
  auto choice = ChooseEpsBySilhouette(fleet.View(), 2);
  ASSERT_TRUE(choice.ok()) << choice.status();
  ExpectRecoversEnvironments(fleet, choice->eps);
}

TEST(EpsSilhouette, ErrorsNameTheBadValue) {
  const std::vector<float> one = {1};
  EXPECT_THAT(ChooseEpsBySilhouette(Line(one), 1).status().message(), HasSubstr("1 point(s)"));
  const std::vector<float> same = {2, 2, 2};
  EXPECT_THAT(ChooseEpsBySilhouette(Line(same), 2).status().message(), HasSubstr("coincide"));
  const std::vector<float> x = {0, 1, 2};
  EXPECT_THAT(ChooseEpsBySilhouette(Line(x), 4).status().message(), HasSubstr("min_pts = 4"));
  std::vector<float> nan = {0, std::nanf("")};
  EXPECT_FALSE(ChooseEpsBySilhouette(Line(nan), 2).ok());
}

}  // namespace
}  // namespace fedec::fl
