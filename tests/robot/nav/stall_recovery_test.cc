#include "robot/nav/stall_recovery.h"

#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

constexpr double kDtS = 0.1;
constexpr double kReachedM = 1.5;

// A 10 x 10 m open map (mu 1, all observed) round the origin.
TraversabilityMap OpenMap() {
  TraversabilityMap map({-5, -5, 0.1, 100, 100});
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) map.SetCell(c, r, 1.0);
  }
  return map;
}

// A wall 0.4 m thick at x in [0.8, 1.2] from the map's edge on one side to y = +-1.5:
// `gap_north` leaves the way round to the north, else to the south.
TraversabilityMap WallWithAGap(bool gap_north) {
  TraversabilityMap map = OpenMap();
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const Eigen::Vector2d p = map.CellCenter(c, r);
      const double y = gap_north ? p.y() : -p.y();
      if (p.x() >= 0.8 && p.x() <= 1.2 && y <= 1.5) map.SetCell(c, r, 0.0);
    }
  }
  return map;
}

TraversabilityMap ClearanceOf(const TraversabilityMap& map) { return map.Inflated(0.35, 0); }

State Step(const State& s, const Control& u) {
  return {s.x_m + u.v_m_per_s * std::cos(s.heading_rad) * kDtS,
          s.y_m + u.v_m_per_s * std::sin(s.heading_rad) * kDtS,
          s.heading_rad + u.omega_rad_per_s * kDtS};
}

// Feeds `recovery` the same pose until it reports a stall; returns the steps it took.
int StandStillUntilStalled(StallRecovery* recovery, const State& s, int max_steps) {
  for (int i = 0; i < max_steps; ++i) {
    if (recovery->Stalled()) return i;
    recovery->Observe(s);
  }
  return -1;
}

class StalledFacingAWall : public ::testing::TestWithParam<bool> {};

TEST_P(StalledFacingAWall, TurnsTowardTheFreeSideAndDrivesOutWithoutTouchingIt) {
  const bool gap_north = GetParam();
  const TraversabilityMap map = WallWithAGap(gap_north);
  const TraversabilityMap clearance = ClearanceOf(map);
  const Eigen::Vector2d goal(4, 0);  // Behind the wall.
  const CostToGo guide(map, goal, CostToGoOptions{});
  StallRecoveryOptions options;
  StallRecovery recovery(options, ControlLimits{}, kDtS);
  State s{0.2, 0, 0};  // Facing the wall, its centre 0.6 m from the wall's face.
  ASSERT_TRUE(Clear(clearance, {s.x_m, s.y_m}, options.clear_mu));
  EXPECT_EQ(StandStillUntilStalled(&recovery, s, 100), 31);  // 3 s of 0.1 s, then the check.

  ASSERT_TRUE(recovery.Start(s, goal, kReachedM, clearance));
  EXPECT_EQ(recovery.recoveries(), 1);
  const std::optional<Control> first = recovery.Next(s, clearance, guide);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->v_m_per_s, 0);  // On the spot first.
  EXPECT_GT(gap_north ? first->omega_rad_per_s : -first->omega_rad_per_s, 0);
  s = Step(s, *first);
  const Eigen::Vector2d from(0.2, 0);
  int steps = 1;
  while (const std::optional<Control> u = recovery.Next(s, clearance, guide)) {
    s = Step(s, *u);
    ASSERT_TRUE(Clear(clearance, {s.x_m, s.y_m}, options.clear_mu)) << s.x_m << ", " << s.y_m;
    ASSERT_LE(++steps, 100);  // max_recovery_s.
  }
  EXPECT_FALSE(recovery.active());
  EXPECT_GT((Eigen::Vector2d(s.x_m, s.y_m) - from).norm(), 0.5);
  EXPECT_GT(gap_north ? s.y_m : -s.y_m, 0.4);  // Out toward the gap.
  const Eigen::Vector2d wall_end(1.0, gap_north ? 1.6 : -1.6);
  EXPECT_LT((Eigen::Vector2d(s.x_m, s.y_m) - wall_end).norm(), 0.8);  // Was 1.7.
}

INSTANTIATE_TEST_SUITE_P(GapNorthAndSouth, StalledFacingAWall, ::testing::Bool());

TEST(StallRecovery, NeverStallsWhileTheRobotProgresses) {
  StallRecovery recovery(StallRecoveryOptions{}, ControlLimits{}, kDtS);
  // 0.08 m/s: slow (undergrowth at a third of v_max would be 0.22), but 0.24 m per 3 s.
  for (int i = 0; i < 600; ++i) {
    recovery.Observe({0.008 * i, 0, 0});
    EXPECT_FALSE(recovery.Stalled()) << "step " << i;
  }
}

TEST(StallRecovery, CountsAtMostMaxRecoveriesWhenTheRobotNeverMoves) {
  const TraversabilityMap map = OpenMap();
  const TraversabilityMap clearance = ClearanceOf(map);
  const Eigen::Vector2d goal(4, 0);
  const CostToGo guide(map, goal, CostToGoOptions{});
  StallRecoveryOptions options;
  options.max_recoveries = 3;
  StallRecovery recovery(options, ControlLimits{}, kDtS);
  const State stuck{0, 0, 0};  // Whatever it is told to do, it does not move.
  int manoeuvre_steps = 0;
  for (int i = 0; i < 2000; ++i) {
    if (recovery.Stalled()) {
      ASSERT_TRUE(recovery.Start(stuck, goal, kReachedM, clearance));
    }
    if (recovery.Next(stuck, clearance, guide)) ++manoeuvre_steps;
    recovery.Observe(stuck);
  }
  EXPECT_EQ(recovery.recoveries(), 3);
  EXPECT_FALSE(recovery.Stalled());
  EXPECT_FALSE(recovery.active());
  EXPECT_EQ(manoeuvre_steps, 3 * 100);  // Each ends at max_recovery_s.
}

TEST(StallRecovery, DoesNothingWhenEveryWayOutIsBlocked) {
  TraversabilityMap map = OpenMap();
  // A ring of obstacles 0.6-0.8 m round the robot: its centre has 0.25 m of room.
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const double d = map.CellCenter(c, r).norm();
      if (d >= 0.6 && d <= 0.8) map.SetCell(c, r, 0.0);
    }
  }
  const TraversabilityMap clearance = ClearanceOf(map);
  const Eigen::Vector2d goal(4, 0);
  const CostToGo guide(map, goal, CostToGoOptions{});
  StallRecovery recovery(StallRecoveryOptions{}, ControlLimits{}, kDtS);
  const State s{0, 0, 0};
  ASSERT_GE(StandStillUntilStalled(&recovery, s, 100), 0);
  EXPECT_FALSE(recovery.Start(s, goal, kReachedM, clearance));
  EXPECT_EQ(recovery.recoveries(), 0);
  EXPECT_FALSE(recovery.Next(s, clearance, guide).has_value());
  EXPECT_FALSE(recovery.Stalled());  // The window starts again.
}

TEST(PlanEscape, LeadsIntoTheGoalCircleWhenTheGoalPointIsBehindAnObstacle) {
  TraversabilityMap map = OpenMap();
  // A branch 0.2 m thick across y in [-3, 0.6] at x = 1.5, the goal point just behind it;
  // the circle's near side is free north-east of the robot, past the branch's end.
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const Eigen::Vector2d p = map.CellCenter(c, r);
      if (p.x() >= 1.4 && p.x() <= 1.6 && p.y() >= -3 && p.y() <= 0.6) map.SetCell(c, r, 0.0);
    }
  }
  const TraversabilityMap clearance = ClearanceOf(map);
  const Eigen::Vector2d goal(2.0, 0);
  const CostToGo guide(map, goal, CostToGoOptions{});
  const State s{0.4, 1.2, 0};  // 1.75 m from the goal, just outside the circle.
  const std::optional<EscapePath> e =
      PlanEscape(s, goal, kReachedM, clearance, StallRecoveryOptions{});
  ASSERT_TRUE(e.has_value());
  EXPECT_LT((e->points.back() - goal).norm(), kReachedM);
  EXPECT_LT(e->value, 1.0);  // Less than a metre to the circle, not round the branch.
}

}  // namespace
}  // namespace fedec::robot::nav
