#include "robot/nav/traversability_map.h"

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

GridSpec SmallGrid() {
  return {.origin_x_m = -1, .origin_y_m = 2, .resolution_m = 0.5, .cols = 8, .rows = 6};
}

TEST(TraversabilityMap, UnobservedCellsAndOffGridPointsHoldThePrior) {
  TraversabilityMap map(SmallGrid(), 0.3);
  EXPECT_FALSE(map.observed(0, 0));
  EXPECT_NEAR(map.Sample(0.1, 3.1).mu, 0.3, 1e-12);
  const MuSample off = map.Sample(-50, 50);
  EXPECT_NEAR(off.mu, 0.3, 1e-12);
  EXPECT_EQ(off.gradient_per_m, Eigen::Vector2d::Zero());
}

TEST(TraversabilityMap, CellOfAndCellCenterAgree) {
  TraversabilityMap map(SmallGrid());
  int col = -1, row = -1;
  ASSERT_TRUE(map.CellOf(0.2, 2.9, &col, &row));
  EXPECT_EQ(col, 2);  // (0.2 - -1) / 0.5 = 2.4.
  EXPECT_EQ(row, 1);  // (2.9 - 2) / 0.5 = 1.8.
  EXPECT_EQ(map.CellCenter(2, 1), Eigen::Vector2d(0.25, 2.75));
  EXPECT_FALSE(map.CellOf(-1.01, 2.5, &col, &row));
  EXPECT_FALSE(map.CellOf(3.0, 2.5, &col, &row));  // x = origin + cols * res is off the grid.
}

TEST(TraversabilityMap, SampleInterpolatesBilinearlyBetweenCentres) {
  TraversabilityMap map(SmallGrid(), 0.0);
  map.SetCell(2, 1, 0.2);
  map.SetCell(3, 1, 0.6);
  map.SetCell(2, 2, 1.0);
  map.SetCell(3, 2, 0.0);
  const Eigen::Vector2d c = map.CellCenter(2, 1);
  EXPECT_NEAR(map.Sample(c.x(), c.y()).mu, 0.2, 1e-12);
  const MuSample mid = map.Sample(c.x() + 0.25, c.y() + 0.25);
  EXPECT_NEAR(mid.mu, (0.2 + 0.6 + 1.0 + 0.0) / 4, 1e-12);
  // Gradient against central differences, away from cell-centre kinks.
  const double x = c.x() + 0.1, y = c.y() + 0.35, h = 1e-6;
  const MuSample s = map.Sample(x, y);
  EXPECT_NEAR(s.gradient_per_m.x(), (map.Sample(x + h, y).mu - map.Sample(x - h, y).mu) / (2 * h),
              1e-6);
  EXPECT_NEAR(s.gradient_per_m.y(), (map.Sample(x, y + h).mu - map.Sample(x, y - h).mu) / (2 * h),
              1e-6);
}

TEST(TraversabilityMap, SetCellClampsToUnitInterval) {
  TraversabilityMap map(SmallGrid());
  map.SetCell(0, 0, 1.7);
  map.SetCell(1, 0, -0.2);
  EXPECT_EQ(map.cell(0, 0), 1.0);
  EXPECT_EQ(map.cell(1, 0), 0.0);
  EXPECT_TRUE(map.observed(1, 0));
}

TEST(TraversabilityMap, InflatedErodesLowMuOutwardByTheRadius) {
  GridSpec spec{.origin_x_m = 0, .origin_y_m = 0, .resolution_m = 0.1, .cols = 50, .rows = 50};
  TraversabilityMap map(spec);
  for (int r = 0; r < 50; ++r) {
    for (int c = 0; c < 50; ++c) map.SetCell(c, r, 1.0);
  }
  map.FillDisk(2.5, 2.5, 0.5, 0.0);
  const TraversabilityMap eroded = map.Inflated(0.3, 0.0);
  EXPECT_NEAR(eroded.Sample(2.5 + 0.75, 2.5).mu, 0.0, 1e-12);  // Within 0.5 + 0.3.
  EXPECT_NEAR(eroded.Sample(2.5 + 0.95, 2.5).mu, 1.0, 1e-12);  // Beyond it.
  EXPECT_NEAR(map.Sample(2.5 + 0.75, 2.5).mu, 1.0, 1e-12);     // The original is untouched.
  const TraversabilityMap blurred = map.Inflated(0.3, 0.2);
  const double edge = blurred.Sample(2.5 + 0.85, 2.5).mu;
  EXPECT_GT(edge, 0.0);
  EXPECT_LT(edge, 1.0);
}

TEST(TraversabilityMap, CropKeepsValuesAndPositionsOfTheWindow) {
  TraversabilityMap map(SmallGrid(), 0.3);
  map.SetCell(3, 2, 0.9);
  const TraversabilityMap crop = map.Crop(0.9, 3.1, 0.6);
  EXPECT_LT(crop.spec().cols, map.spec().cols);
  const Eigen::Vector2d c = map.CellCenter(3, 2);
  EXPECT_NEAR(crop.Sample(c.x(), c.y()).mu, 0.9, 1e-12);
  int col = 0, row = 0;
  ASSERT_TRUE(crop.CellOf(c.x(), c.y(), &col, &row));
  EXPECT_TRUE(crop.observed(col, row));
  EXPECT_NEAR(crop.Sample(5.0, 5.0).mu, 0.3, 1e-12);  // Off the window: the prior.
}

}  // namespace
}  // namespace fedec::robot::nav
