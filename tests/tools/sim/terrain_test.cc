#include "tools/sim/terrain.h"

#include <set>
#include <string>

#include "gtest/gtest.h"

namespace fedec::sim {
namespace {

TEST(Terrain, HasAtLeastEightDistinctTypesWithTractionInRange) {
  ASSERT_GE(AllTerrains().size(), 8u);
  std::set<std::string> names;
  for (const TerrainSpec& t : AllTerrains()) {
    names.insert(t.name);
    EXPECT_GT(t.mu, 0.0f) << t.name;
    EXPECT_LE(t.mu, 1.0f) << t.name;
    EXPECT_GT(t.nu, 0.0f) << t.name;
    EXPECT_LE(t.nu, 1.0f) << t.name;
  }
  EXPECT_EQ(names.size(), AllTerrains().size());
}

// The concept shift of the fleet: look-alike terrains with opposite meanings.
TEST(Terrain, LookAlikePairsDifferInTraction) {
  const std::pair<TerrainId, TerrainId> pairs[] = {{TerrainId::kGrass, TerrainId::kUndergrowth},
                                                   {TerrainId::kDirt, TerrainId::kSand}};
  for (auto [a, b] : pairs) {
    const TerrainSpec &ta = Terrain(a), &tb = Terrain(b);
    EXPECT_LT(cv::norm(ta.bgr - tb.bgr), 0.1) << ta.name << " vs " << tb.name;
    EXPECT_GT(std::abs(ta.mu - tb.mu), 0.3f) << ta.name << " vs " << tb.name;
  }
}

TEST(Terrain, AlbedoIsDeterministicAndInRange) {
  for (int id = 0; id < kTerrainCount; ++id) {
    for (float x = -3; x < 3; x += 0.37f) {
      const cv::Vec3f a = TerrainAlbedo(static_cast<TerrainId>(id), x, 2 * x, 1.0f, 9);
      const cv::Vec3f b = TerrainAlbedo(static_cast<TerrainId>(id), x, 2 * x, 1.0f, 9);
      EXPECT_EQ(a, b);
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(a[k], 0.0f);
        EXPECT_LE(a[k], 1.0f);
      }
    }
  }
}

TEST(Terrain, TractionByteRounds) {
  EXPECT_EQ(TractionByte(0.0f), 0);
  EXPECT_EQ(TractionByte(1.0f), 255);
  EXPECT_EQ(TractionByte(0.88f), 224);
}

}  // namespace
}  // namespace fedec::sim
