#include "tools/sim/terrain.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "tools/sim/noise.h"

namespace fedec::sim {
namespace {

// name, bgr, bgr_secondary, texture, feature_m, grain, mu, nu
const TerrainSpec kTerrains[kTerrainCount] = {
    {"grass",
     {0.16f, 0.47f, 0.27f},
     {0.10f, 0.34f, 0.22f},
     TextureKind::kBlades,
     0.6f,
     0.10f,
     0.88f,
     0.82f},
    {"undergrowth",
     {0.15f, 0.44f, 0.26f},
     {0.09f, 0.31f, 0.21f},
     TextureKind::kBlades,
     0.5f,
     0.12f,
     0.22f,
     0.30f},
    {"leaf_litter",
     {0.10f, 0.26f, 0.42f},
     {0.08f, 0.17f, 0.27f},
     TextureKind::kBlotches,
     0.25f,
     0.10f,
     0.62f,
     0.55f},
    {"dirt",
     {0.26f, 0.38f, 0.50f},
     {0.20f, 0.30f, 0.40f},
     TextureKind::kBlotches,
     0.8f,
     0.06f,
     0.80f,
     0.74f},
    {"mud",
     {0.09f, 0.15f, 0.21f},
     {0.13f, 0.18f, 0.22f},
     TextureKind::kWet,
     1.2f,
     0.04f,
     0.30f,
     0.36f},
    {"sand",
     {0.30f, 0.43f, 0.56f},
     {0.26f, 0.37f, 0.48f},
     TextureKind::kGrain,
     1.0f,
     0.07f,
     0.45f,
     0.50f},
    {"gravel",
     {0.42f, 0.44f, 0.46f},
     {0.30f, 0.31f, 0.33f},
     TextureKind::kGrain,
     0.3f,
     0.18f,
     0.56f,
     0.48f},
    {"asphalt",
     {0.19f, 0.19f, 0.20f},
     {0.14f, 0.14f, 0.15f},
     TextureKind::kSmooth,
     2.0f,
     0.05f,
     0.95f,
     0.90f},
    {"concrete",
     {0.58f, 0.60f, 0.60f},
     {0.50f, 0.52f, 0.53f},
     TextureKind::kSmooth,
     1.5f,
     0.04f,
     0.92f,
     0.86f},
    {"paint",
     {0.82f, 0.85f, 0.86f},
     {0.74f, 0.77f, 0.78f},
     TextureKind::kSmooth,
     0.7f,
     0.03f,
     0.86f,
     0.84f},
};

// The coarse mix between the two colours, in [0, 1], shaped per texture kind.
float CoarsePattern(const TerrainSpec& t, float x, float y, uint64_t seed) {
  const float s = 1.0f / t.feature_m;
  switch (t.texture) {
    case TextureKind::kBlades: {
      // Tufts: medium noise, plus streaks stretched along one axis like blades.
      float tuft = FractalNoise(x * s, y * s, 2, seed);
      float blades = ValueNoise(x * 30.0f, y * 6.0f, seed + 11);
      return 0.6f * tuft + 0.4f * blades;
    }
    case TextureKind::kBlotches:
      return FractalNoise(x * s, y * s, 3, seed) > 0.52f ? 0.85f : 0.15f;
    case TextureKind::kGrain:
      return FractalNoise(x * s, y * s, 2, seed);
    case TextureKind::kSmooth:
      return 0.5f + 0.5f * (FractalNoise(x * s, y * s, 2, seed) - 0.5f);
    case TextureKind::kWet: {
      float puddle = FractalNoise(x * s, y * s, 2, seed);
      return puddle > 0.6f ? 1.0f : 0.3f * puddle;
    }
  }
  return 0.5f;
}

}  // namespace

const TerrainSpec& Terrain(TerrainId id) {
  const int i = static_cast<int>(id);
  CHECK(i >= 0 && i < kTerrainCount);
  return kTerrains[i];
}

std::span<const TerrainSpec> AllTerrains() { return kTerrains; }

cv::Vec3f TerrainAlbedo(TerrainId id, float x, float y, float detail, uint64_t seed) {
  const TerrainSpec& t = Terrain(id);
  const uint64_t tseed = seed * 31 + static_cast<uint64_t>(id);
  const float m = CoarsePattern(t, x, y, tseed);
  cv::Vec3f c = t.bgr * (1.0f - m) + t.bgr_secondary * m;
  if (detail > 0.0f) {
    const float cell = 0.02f;
    float g = LatticeHash(static_cast<int64_t>(std::floor(x / cell)),
                          static_cast<int64_t>(std::floor(y / cell)), tseed + 5) -
              0.5f;
    c *= 1.0f + 2.0f * t.grain * detail * g;
  }
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k], 0.0f, 1.0f);
  return c;
}

}  // namespace fedec::sim
