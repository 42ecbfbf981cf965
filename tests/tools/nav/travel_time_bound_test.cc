#include "tools/nav/travel_time_bound.h"

#include <cmath>

#include "tools/sim/terrain.h"
#include "gtest/gtest.h"

namespace fedec::nav {
namespace {

// A 24 x 24 m world of one terrain (the default cell terrain, grass).
std::unique_ptr<sim::World> Field() { return std::make_unique<sim::World>("test", 12.0f, 0.1f, 7); }

sim::Obstacle Trunk(float x, float y, float radius) {
  sim::Obstacle o;
  o.kind = sim::ObstacleKind::kTreeTrunk;
  o.shape = sim::Shape::kCylinder;
  o.x = x;
  o.y = y;
  o.radius = radius;
  o.z_min = 0;
  o.z_max = 4;
  return o;
}

TEST(TravelTimeBound, InTheOpenIsTheStraightDistanceOverTheTerrainsSpeed) {
  const auto world = Field();
  const double mu = sim::Terrain(world->TerrainAt(0, 0)).mu;
  TravelTimeOptions o;
  const double t = TravelTimeBound(*world, sim::RobotSpec{}, {-8, 0}, {8, 0}, o);
  const double straight = (16 - o.reached_m) / (mu * o.v_max_m_per_s);
  EXPECT_GT(t, straight - 0.2 / mu);  // Up to a cell either end.
  EXPECT_LT(t, straight + 0.2 / mu);
}

TEST(TravelTimeBound, SlowerTerrainOnTheLineIsPaidForOrGoneRound) {
  auto world = Field();
  TravelTimeOptions o;
  const double open = TravelTimeBound(*world, sim::RobotSpec{}, {-8, 0}, {8, 0}, o);
  // A band of mud 4 m wide across the whole world: no way round it.
  for (int iy = 0; iy < world->cells(); ++iy) {
    for (int ix = 0; ix < world->cells(); ++ix) {
      const float x = world->CellCentre(ix);
      if (std::abs(x) < 2) world->SetCell(ix, iy, sim::TerrainId::kMud);
    }
  }
  const double mud = TravelTimeBound(*world, sim::RobotSpec{}, {-8, 0}, {8, 0}, o);
  const double grass_mu = sim::Terrain(world->TerrainAt(-8, 0)).mu;
  const double mud_mu = sim::Terrain(sim::TerrainId::kMud).mu;
  EXPECT_NEAR(mud - open, 4 / mud_mu - 4 / grass_mu, 0.5);
}

TEST(TravelTimeBound, AWallOfTrunksIsGoneRoundAndAClosedOneIsInfinite) {
  auto world = Field();
  TravelTimeOptions o;
  o.margin_m = 8;
  const double open = TravelTimeBound(*world, sim::RobotSpec{}, {-6, 0}, {6, 0}, o);
  for (float y = -5; y <= 5; y += 0.5f) world->obstacles().push_back(Trunk(0, y, 0.3f));
  const double round = TravelTimeBound(*world, sim::RobotSpec{}, {-6, 0}, {6, 0}, o);
  EXPECT_GT(round, open + 1);
  EXPECT_TRUE(std::isfinite(round));
  for (float y = -12; y <= 12; y += 0.5f) world->obstacles().push_back(Trunk(0, y, 0.3f));
  EXPECT_TRUE(std::isinf(TravelTimeBound(*world, sim::RobotSpec{}, {-6, 0}, {6, 0}, o)));
}

}  // namespace
}  // namespace fedec::nav
