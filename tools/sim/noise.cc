#include "tools/sim/noise.h"

#include <cmath>

#include "tools/sim/rng.h"

namespace fedec::sim {

float LatticeHash(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = SplitMix64(seed ^ SplitMix64(static_cast<uint64_t>(x) * 0x9E3779B1ull +
                                            (static_cast<uint64_t>(y) << 32)));
  return static_cast<float>(h >> 40) * 0x1.0p-24f;
}

float ValueNoise(float x, float y, uint64_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = LatticeHash(ix, iy, seed), b = LatticeHash(ix + 1, iy, seed);
  const float c = LatticeHash(ix, iy + 1, seed), d = LatticeHash(ix + 1, iy + 1, seed);
  const float top = a + (b - a) * tx, bottom = c + (d - c) * tx;
  return top + (bottom - top) * ty;
}

float FractalNoise(float x, float y, int octaves, uint64_t seed) {
  float sum = 0.0f, amplitude = 1.0f, total = 0.0f;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(x, y, seed + static_cast<uint64_t>(o) * 7919);
    total += amplitude;
    x *= 2.0f;
    y *= 2.0f;
    amplitude *= 0.5f;
  }
  return sum / total;
}

}  // namespace fedec::sim
