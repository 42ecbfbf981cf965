// Rng: the synthetic world's random numbers, bit-identical on every platform and standard
// library (std:: distributions are not), so that `fedec synth --seed S` writes the same
// bytes everywhere. xoshiro256** seeded through splitmix64; normals by Box-Muller.
//
// Thread-safety: a value; one Rng per thread. Derive independent streams with Fork().
#ifndef FEDEC_TOOLS_SIM_RNG_H_
#define FEDEC_TOOLS_SIM_RNG_H_

#include <cmath>
#include <cstdint>

namespace fedec::sim {

// splitmix64: a bijective mixer, also used to hash coordinates into noise.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (uint64_t& s : s_) s = x = SplitMix64(x);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi]. REQUIRES: lo <= hi.
  int64_t Int(int64_t lo, int64_t hi) {
    return lo + static_cast<int64_t>(Next() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  double Normal(double mean = 0.0, double stddev = 1.0) {
    double u1 = Uniform(), u2 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // Cheap zero-mean, unit-variance noise (the sum of two uniforms, triangular), for
  // per-pixel sensor noise where the exact shape does not matter.
  double Triangular() { return (Uniform() + Uniform() - 1.0) * 2.449489742783178; }
  // An independent stream for sub-task `id` (a robot, an episode).
  Rng Fork(uint64_t id) { return Rng(SplitMix64(Next() ^ SplitMix64(id))); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_RNG_H_
