#include "robot/nav/cost_to_go.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TraversabilityMap Open(double mu) {
  GridSpec spec{.origin_x_m = -5, .origin_y_m = -5, .resolution_m = 0.1, .cols = 100, .rows = 100};
  TraversabilityMap map(spec);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) map.SetCell(c, r, mu);
  }
  return map;
}

TEST(CostToGo, OnOpenGroundIsTheOctileDistance) {
  const CostToGo field(Open(1.0), {2.25, 0.25}, CostToGoOptions{});
  EXPECT_NEAR(field.Sample(2.25, 0.25).value, 0.0, 1e-9);
  EXPECT_NEAR(field.Sample(-2.75, 0.25).value, 5.0, 1e-9);  // Cell centres on a row.
  // 8 cells across and 3 up: 3 diagonal steps of 0.5 m and 5 straight ones.
  EXPECT_NEAR(field.Sample(-1.75, -1.25).value, 3 * 0.5 * std::sqrt(2.0) + 5 * 0.5, 1e-9);
  const FieldSample s = field.Sample(-2.6, 0.3);
  EXPECT_LT(s.gradient.x(), -0.9);  // Falls toward the goal (+x).
}

TEST(CostToGo, SlowGroundCostsItsTravelTime) {
  CostToGoOptions options;
  options.metric = GuideMetric::kTravelTime;
  const CostToGo field(Open(0.25), {2.25, 0.25}, options);
  EXPECT_NEAR(field.Sample(-2.75, 0.25).value, 5.0 / 0.25, 1e-9);  // 5 m at a quarter speed.
}

TEST(CostToGo, WeightedLengthChargesSlowGroundItsWeight) {
  CostToGoOptions options;  // The default metric.
  options.traversability_per_m = 4.0;
  const CostToGo field(Open(0.5), {2.25, 0.25}, options);
  EXPECT_NEAR(field.Sample(-2.75, 0.25).value, 5.0 * (1 + 4.0 * 0.5), 1e-9);
}

TEST(CostToGo, TravelTimeGoesRoundASlowPatchThatWeightedLengthCutsThrough) {
  // A 2 x 4 m patch of mu 0.22 (undergrowth) across the line, leaf litter (0.62) elsewhere.
  TraversabilityMap map = Open(0.62);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const Eigen::Vector2d p = map.CellCenter(c, r);
      if (std::abs(p.x()) < 1.0 && std::abs(p.y()) < 2.0) map.SetCell(c, r, 0.22);
    }
  }
  const Eigen::Vector2d goal(4.25, 0.25);
  CostToGoOptions weighted, time;
  weighted.metric = GuideMetric::kWeightedLength;
  time.metric = GuideMetric::kTravelTime;
  const CostToGo time_field(map, goal, time), weighted_field(map, goal, weighted);
  // Straight along the row from (-2.75, 0.25): 14 edges of 0.5 m, 9 on leaf litter, 3 in
  // the patch, 2 across its edges (mean mu 0.42).
  const double straight_time = 0.5 * (9 / 0.62 + 3 / 0.22 + 2 / 0.42);
  const double straight_weighted =
      0.5 * (9 * (1 + 4 * 0.38) + 3 * (1 + 4 * 0.78) + 2 * (1 + 4 * 0.58));
  EXPECT_NEAR(weighted_field.Sample(-2.75, 0.25).value, straight_weighted, 1e-9);  // Through.
  EXPECT_LT(time_field.Sample(-2.75, 0.25).value, straight_time - 1.0);            // Round.
}

TEST(CostToGo, GoesAroundAWallAndStaysFiniteBehindIt) {
  TraversabilityMap map = Open(1.0);
  for (int r = 0; r < 100; ++r) {
    const Eigen::Vector2d p = map.CellCenter(50, r);
    if (std::abs(p.y()) < 3.0) {
      for (int c = 48; c <= 52; ++c) map.SetCell(c, r, 0.0);  // A wall at x = 0, |y| < 3.
    }
  }
  const CostToGo field(map, {3.0, 0.0}, CostToGoOptions{});
  const double behind = field.Sample(-3.0, 0.0).value;
  EXPECT_GT(behind, 2 * std::hypot(3.0, 3.0));  // Around the end of the wall, not through.
  EXPECT_LT(behind, 2 * std::hypot(3.0, 3.5) + 2.0);
  // Behind the wall above its middle, the way is along it toward its +y end.
  const FieldSample s = field.Sample(-1.6, 1.0);
  EXPECT_LT(s.gradient.y(), 0.0);
  EXPECT_TRUE(std::isfinite(field.Sample(0.0, 0.0).value));   // Inside the wall.
  EXPECT_TRUE(std::isfinite(field.Sample(40.0, 0.0).value));  // Off the grid.
}

// A goal just behind a bush: with a goal radius the guide leads into the goal circle on
// the near side instead of round the bush to the goal point.
TEST(CostToGo, WithAGoalRadiusLeadsIntoTheCircleOnTheNearSideOfABush) {
  TraversabilityMap map = Open(1.0);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const Eigen::Vector2d p = map.CellCenter(c, r);
      if (std::abs(p.x() - 2.0) < 0.4 && std::abs(p.y()) < 2.0) map.SetCell(c, r, 0.0);
    }
  }
  const Eigen::Vector2d goal(2.7, 0.0);  // 0.3 m east of the bush's east face.
  CostToGoOptions point, circle;
  point.resolution_m = circle.resolution_m = 0.1;  // The map's cells.
  circle.goal_radius_m = 1.25;
  const CostToGo to_point(map, goal, point), to_circle(map, goal, circle);
  // The circle's open cells west of the bush begin at x = 1.55 (cell centres): from 0.55
  // that is ten cells of open ground (the 1e-9 is the sum's rounding).
  EXPECT_NEAR(to_circle.Sample(0.55, 0.05).value, 1.0, 1e-9);
  EXPECT_LT(to_circle.Sample(0.55, 0.05).gradient.x(), 0.0);  // Downhill is east, at it.
  EXPECT_GT(to_point.Sample(0.55, 0.05).value, 5.0);          // Round the bush's 2 m ends.
  EXPECT_EQ(to_circle.Sample(1.55, 0.05).value, 0.0);
  // Only open cells are sources: the bush inside the circle is not one.
  EXPECT_GT(to_circle.Sample(2.05, 0.05).value, 0.0);
}

}  // namespace
}  // namespace fedec::robot::nav
