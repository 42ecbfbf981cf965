// Terrain types of the synthetic world: each has a look (a colour distribution and a
// procedural texture) and a meaning (the traction coefficients mu, nu of the WayFAST
// kinodynamic model x' = mu v cos(psi), y' = mu v sin(psi), psi' = nu omega).
//
// Two pairs are built to look alike and mean different things, which is what makes the
// fleet non-IID in concept and not only in covariates: kGrass (park lawn, carries the
// robot) and kUndergrowth (forest floor vegetation, the robot bogs down), kDirt (forest
// trail, firm) and kSand (park playground, loose).
//
// Thread-safety: immutable tables and pure functions.
#ifndef FEDEC_TOOLS_SIM_TERRAIN_H_
#define FEDEC_TOOLS_SIM_TERRAIN_H_

#include <cstdint>
#include <span>

#include "opencv2/core.hpp"

namespace fedec::sim {

enum class TerrainId : uint8_t {
  kGrass = 0,
  kUndergrowth,
  kLeafLitter,
  kDirt,
  kMud,
  kSand,
  kGravel,
  kAsphalt,
  kConcrete,
  kPaint,
};
inline constexpr int kTerrainCount = 10;

enum class TextureKind { kBlades, kBlotches, kGrain, kSmooth, kWet };

struct TerrainSpec {
  const char* name;
  cv::Vec3f bgr;            // Mean albedo, B, G, R in [0, 1].
  cv::Vec3f bgr_secondary;  // Second colour the texture mixes in.
  TextureKind texture;
  float feature_m;  // Size of the texture's coarse features.
  float grain;      // Amplitude of the fine per-2-cm grain.
  float mu;         // Traction of linear motion, in [0, 1].
  float nu;         // Traction of rotation, in [0, 1].
};

const TerrainSpec& Terrain(TerrainId id);
std::span<const TerrainSpec> AllTerrains();

// The albedo (B, G, R in [0, 1]) of terrain `id` at ground point (x, y) in metres.
// `detail` in [0, 1] fades the fine grain out with distance, as a camera's pixels
// average it away (1 = full detail).
cv::Vec3f TerrainAlbedo(TerrainId id, float x, float y, float detail, uint64_t seed);

// The label byte of a traction value: round(255 * value).
inline uint8_t TractionByte(float value) { return static_cast<uint8_t>(value * 255.0f + 0.5f); }

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_TERRAIN_H_
