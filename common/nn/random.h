// Deterministic random numbers for weight initialisation, shuffling and augmentation.
//
// Rng is SplitMix64: small, fast, and the same sequence on every platform for a seed.
// HashUniform is a stateless counter-based draw (value i of stream `seed`), exactly
// reproducible in Python with integer arithmetic (tests/data/nn/make_golden.py uses it
// to build the same weights as the C++ tests without shipping them).
//
// Thread-safety: an Rng is not thread-safe; HashUniform is a pure function.
#ifndef FEDEC_COMMON_NN_RANDOM_H_
#define FEDEC_COMMON_NN_RANDOM_H_

#include <cstdint>

#include "common/nn/tensor.h"

namespace fedec::nn {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next();
  // Uniform in [0, 1) with 24 random bits (exact in float32).
  float Uniform();
  // Uniform in [lo, hi).
  float Uniform(float lo, float hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n). REQUIRES: n > 0.
  uint64_t Below(uint64_t n);
  // Standard normal (Box-Muller).
  float Normal();

 private:
  uint64_t state_;
};

// SplitMix64's output function.
uint64_t Mix64(uint64_t x);

// The i-th value of stream `seed`, uniform in [-1, 1) on a grid of 2^-23:
//   u = Mix64(seed * 0x9E3779B97F4A7C15 + i) >> 40;  value = u / 2^23 - 1.
float HashUniform(uint64_t seed, uint64_t i);

// Fills t with values uniform in [-bound, bound).
void FillUniform(Rng* rng, float bound, Tensor* t);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_RANDOM_H_
