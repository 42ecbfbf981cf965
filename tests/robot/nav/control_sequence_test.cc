#include "robot/nav/control_sequence.h"

#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(ControlSequence, RolloutReturnsTheStateAfterEachStep) {
  const std::vector<State> s = Rollout({0, 0, 0}, ControlSequence(3, {1.0, 0.0}), {}, 0.5);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[0].x_m, 0.5, 1e-12);
  EXPECT_NEAR(s[2].x_m, 1.5, 1e-12);
}

TEST(ControlSequence, ClampRespectsTheBox) {
  const ControlLimits limits{0.8, 0.5};
  const Control c = Clamp({-1.0, 3.0}, limits);
  // Exact on every CPU: Clamp returns a bound or its negation, copied (all four).
  EXPECT_EQ(c.v_m_per_s, 0.0);
  EXPECT_EQ(c.omega_rad_per_s, 0.5);
  EXPECT_EQ(Clamp({2.0, -3.0}, limits).v_m_per_s, 0.8);
  EXPECT_EQ(Clamp({2.0, -3.0}, limits).omega_rad_per_s, -0.5);
}

TEST(ControlSequence, ShiftDropsTheFirstAndRepeatsTheLast) {
  const ControlSequence s = ShiftedByOneStep({{1, 0}, {2, 0}, {3, 0}});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].v_m_per_s, 2);
  EXPECT_EQ(s[1].v_m_per_s, 3);
  EXPECT_EQ(s[2].v_m_per_s, 3);
}

TEST(ControlSequence, ArcCandidatesAreStraightThenBothSides) {
  const auto arcs = ArcCandidates(4, {1.0, 2.0}, {0.5, 1.0});
  ASSERT_EQ(arcs.size(), 5u);
  EXPECT_EQ(arcs[0][0].omega_rad_per_s, 0.0);
  EXPECT_EQ(arcs[1][3].omega_rad_per_s, 1.0);
  EXPECT_EQ(arcs[2][3].omega_rad_per_s, -1.0);
  EXPECT_EQ(arcs[4][0].omega_rad_per_s, -2.0);
}

TEST(ControlSequence, TowardGoalTurnsTowardAGoalOnTheLeft) {
  const ControlSequence c = TowardGoal({0, 0, 0}, {0, 5}, 30, {1.0, 1.0}, {}, 0.1);
  EXPECT_EQ(c[0].omega_rad_per_s, 1.0);  // Saturated: 90 degrees to turn.
  const State end = Rollout({0, 0, 0}, c, {}, 0.1).back();
  EXPECT_LT(std::abs(WrapAngle(std::atan2(5 - end.y_m, -end.x_m) - end.heading_rad)), 0.2);
}

}  // namespace
}  // namespace fedec::robot::nav
