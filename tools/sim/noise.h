// Procedural noise for textures and terrain layout: value noise on a unit lattice with
// smooth interpolation, and its fractal sum. Pure functions of (x, y, seed).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_SIM_NOISE_H_
#define FEDEC_TOOLS_SIM_NOISE_H_

#include <cstdint>

namespace fedec::sim {

// In [0, 1), smooth, with features about one unit apart.
float ValueNoise(float x, float y, uint64_t seed);
// Sum of `octaves` octaves (frequency x2, amplitude x0.5), normalised to [0, 1).
float FractalNoise(float x, float y, int octaves, uint64_t seed);
// A hash of an integer lattice point in [0, 1) (white noise).
float LatticeHash(int64_t x, int64_t y, uint64_t seed);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_NOISE_H_
