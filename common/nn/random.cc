#include "common/nn/random.h"

#include <cmath>

#include "common/base/check.h"

namespace fedec::nn {

uint64_t Mix64(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

uint64_t Rng::Next() {
  state_ += 0x9E3779B97F4A7C15ULL;
  return Mix64(state_);
}

float Rng::Uniform() { return static_cast<float>(Next() >> 40) * (1.0f / 16777216.0f); }

uint64_t Rng::Below(uint64_t n) {
  CHECK_GT(n, 0u);
  return Next() % n;
}

float Rng::Normal() {
  const double u1 = (static_cast<double>(Next() >> 11) + 1.0) * (1.0 / 9007199254740993.0);
  const double u2 = static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0);
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
}

float HashUniform(uint64_t seed, uint64_t i) {
  const uint64_t u = Mix64(seed * 0x9E3779B97F4A7C15ULL + i) >> 40;
  return static_cast<float>(u) * (1.0f / 8388608.0f) - 1.0f;
}

void FillUniform(Rng* rng, float bound, Tensor* t) {
  for (int64_t i = 0; i < t->size(); ++i) (*t)[i] = rng->Uniform(-bound, bound);
}

}  // namespace fedec::nn
