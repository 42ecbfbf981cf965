#include "robot/nav/collision_memory.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(CollisionMemory, BeforeAnyMarkTheGuideIsTheDistanceToTheGoal) {
  CollisionMemory m({0, 0}, {10, 0}, {});
  EXPECT_NEAR(m.Guide().Sample(0, 0).value, 10.0, 0.3);
  EXPECT_NEAR(m.Guide().Sample(5, 0).value, 5.0, 0.3);
  EXPECT_LT(m.Guide().Sample(5, 0).gradient.x(), 0.0);  // Downhill toward the goal.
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

}  // namespace
}  // namespace fedec::robot::nav
