#include "robot/nav/collision_memory.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(CollisionMemory, BeforeAnyMarkTheGuideIsTheDistanceToTheGoal) {
  CollisionMemory m({0, 0}, {10, 0}, {});
  EXPECT_NEAR(m.Guide().Sample(0, 0).value, 10.0, 0.3);
  EXPECT_NEAR(m.Guide().Sample(5, 0).value, 5.0, 0.3);
  EXPECT_LT(m.Guide().Sample(5, 0).gradient.x(), 0.0);  // Downhill toward the goal.
}

TEST(CollisionMemory, WithAGoalRadiusTheGuideIsTheDistanceToTheGoalCircle) {
  CollisionMemoryOptions options;
  options.goal_radius_m = 1.5;
  CollisionMemory m({0, 0}, {10, 0}, options);
  EXPECT_NEAR(m.Guide().Sample(0, 0).value, 8.5, 0.3);
  EXPECT_EQ(m.Guide().Sample(9.0, 0).value, 0.0);  // Inside the circle.
  // A remembered obstacle inside the circle is no source: its cell is round it.
  m.MarkBlocked(9.0, 0);
  EXPECT_GT(m.Guide().Sample(9.0, 0).value, 0.0);
}

TEST(CollisionMemory, TheGuideGoesRoundAMarkedWall) {
  CollisionMemory m({0, 0}, {10, 0}, {});
  for (double y = -4; y <= 4; y += 0.1) m.MarkBlocked(5, y);
  EXPECT_GT(m.blocked_cells(), 30);
  // From just in front of the wall the way is round one of its ends: at least
  // 2 * sqrt(4^2 + 0.5^2) ~ 8 m against 5.5 m straight.
  EXPECT_GT(m.Guide().Sample(4.5, 0).value, 7.5);
  // Going north or south is downhill there, not straight on.
  EXPECT_LT(std::fabs(m.Guide().Sample(4.3, 0.6).gradient.x()),
            std::fabs(m.Guide().Sample(4.3, 0.6).gradient.y()) + 1.0);
}

TEST(CollisionMemory, MarksOnceAndClearsWhereTheRobotStands) {
  CollisionMemory m({0, 0}, {10, 0}, {});
  EXPECT_TRUE(m.MarkBlocked(3, 1));
  EXPECT_FALSE(m.MarkBlocked(3.01, 1.01));  // The same 0.25 m cell.
  EXPECT_TRUE(m.blocked(3, 1));
  EXPECT_EQ(m.blocked_cells(), 1);
  EXPECT_TRUE(m.Clear(3, 1));
  EXPECT_FALSE(m.Clear(3, 1));
  EXPECT_FALSE(m.blocked(3, 1));
  EXPECT_EQ(m.blocked_cells(), 0);
}

TEST(CollisionMemory, IgnoresPointsOffItsGrid) {
  CollisionMemory m({0, 0}, {10, 0}, {});
  EXPECT_FALSE(m.MarkBlocked(100, 0));  // 15 m margin.
  EXPECT_FALSE(m.blocked(100, 0));
  EXPECT_EQ(m.blocked_cells(), 0);
}

TEST(CollisionMemory, BlocksACellOnlyOnceEnoughPlansSaidSo) {
  CollisionMemoryOptions o;
  o.hits_to_block = 3;
  CollisionMemory m({0, 0}, {10, 0}, o);
  const std::vector<Eigen::Vector2d> plan = {{3, 1}};
  EXPECT_EQ(m.Observe(plan), 0);
  EXPECT_EQ(m.Observe(plan), 0);
  EXPECT_FALSE(m.blocked(3, 1));
  EXPECT_EQ(m.Observe(plan), 1);
  EXPECT_TRUE(m.blocked(3, 1));
  EXPECT_EQ(m.Observe(plan), 0);  // Already blocked.
  EXPECT_EQ(m.blocked_cells(), 1);
}

TEST(CollisionMemory, CountsACellOncePerPlanHoweverManyCandidatesHitIt) {
  CollisionMemoryOptions o;
  o.hits_to_block = 2;
  CollisionMemory m({0, 0}, {10, 0}, o);
  const std::vector<Eigen::Vector2d> one_plan = {{3, 1}, {3.01, 1.01}, {3.05, 1.05}};
  EXPECT_EQ(m.Observe(one_plan), 0);
  EXPECT_FALSE(m.blocked(3, 1));
}

TEST(CollisionMemory, ClearingACellForgetsItsEvidence) {
  CollisionMemoryOptions o;
  o.hits_to_block = 2;
  CollisionMemory m({0, 0}, {10, 0}, o);
  const std::vector<Eigen::Vector2d> plan = {{3, 1}};
  EXPECT_EQ(m.Observe(plan), 0);
  m.Clear(3, 1);  // The robot drove there: the alarm was false.
  EXPECT_EQ(m.Observe(plan), 0);
  EXPECT_FALSE(m.blocked(3, 1));
  EXPECT_EQ(m.Observe(plan), 1);
}

TEST(CollisionMemory, WithOneHitObserveBlocksAsMarkBlockedDoes) {
  CollisionMemory a({0, 0}, {10, 0}, {}), b({0, 0}, {10, 0}, {});
  const std::vector<Eigen::Vector2d> plan = {{3, 1}, {5, -2}, {100, 100}};
  EXPECT_EQ(a.Observe(plan), 2);
  for (const Eigen::Vector2d& q : plan) b.MarkBlocked(q.x(), q.y());
  EXPECT_EQ(a.blocked_cells(), b.blocked_cells());
  EXPECT_NEAR(a.Guide().Sample(0, 0).value, b.Guide().Sample(0, 0).value, 1e-12);
}

}  // namespace
}  // namespace fedec::robot::nav
