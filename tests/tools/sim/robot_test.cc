#include "tools/sim/robot.h"

#include <cmath>

#include "tools/sim/episode.h"
#include "tools/sim/labels.h"
#include "gtest/gtest.h"

namespace fedec::sim {
namespace {

World FlatWorld(TerrainId terrain) {
  World world("test", 20, 0.5f, 1);
  for (int y = 0; y < world.cells(); ++y) {
    for (int x = 0; x < world.cells(); ++x) world.SetCell(x, y, terrain);
  }
  return world;
}

TEST(Robot, TractionScalesSpeedAndTurnRate) {
  for (TerrainId id : {TerrainId::kAsphalt, TerrainId::kUndergrowth}) {
    World world = FlatWorld(id);
    RobotSpec spec;
    RobotState s;
    for (int i = 0; i < 20; ++i) s = StepRobot(world, spec, s, 1.0f, 0.5f);  // 1 s.
    EXPECT_NEAR(s.pose.yaw, 0.5f * Terrain(id).nu, 1e-4f) << Terrain(id).name;
    const float arc = std::hypot(s.pose.x, s.pose.y);
    EXPECT_NEAR(arc, Terrain(id).mu, 0.02f) << Terrain(id).name;
  }
}

TEST(Robot, StopsAtAnObstacleAndStaysStopped) {
  World world = FlatWorld(TerrainId::kAsphalt);
  Obstacle wall;
  wall.shape = Shape::kBox;
  wall.x = 1.0f;
  wall.half_x = 0.1f;
  wall.half_y = 3.0f;
  wall.z_max = 2.0f;
  world.obstacles().push_back(wall);
  RobotSpec spec;
  RobotState s;
  for (int i = 0; i < 40; ++i) s = StepRobot(world, spec, s, 1.0f, 0.0f);
  EXPECT_TRUE(s.collided);
  EXPECT_EQ(s.obstacle, 0);
  EXPECT_LT(s.pose.x, 1.0f - 0.1f - spec.radius_m + 1e-3f);
  EXPECT_GT(s.pose.x, 0.5f);
}

TEST(BadgrLabels, CollisionFlagsFromTheCollisionStepAndDoneAfterTheLogEnds) {
  Episode e;
  e.commands = {{1, 0}, {1, 0.5f}, {1, 0}, {1, 0}};
  e.collision_step = 2;
  BadgrLabels l = MakeBadgrLabels(e, 1, 5);
  EXPECT_EQ(l.collision, (std::vector<uint8_t>{0, 1, 1, 1, 1}));
  EXPECT_EQ(l.done, (std::vector<uint8_t>{0, 0, 0, 0, 0}));
  e.collision_step = -1;
  l = MakeBadgrLabels(e, 2, 4);
  EXPECT_EQ(l.collision, (std::vector<uint8_t>{0, 0, 0, 0}));
  EXPECT_EQ(l.done, (std::vector<uint8_t>{0, 0, 1, 1}));
  EXPECT_EQ(l.actions[3], e.commands.back());
}

}  // namespace
}  // namespace fedec::sim
