#include "common/net/backoff.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::net {

Backoff::Backoff(const BackoffOptions& options, uint64_t seed) : options_(options), rng_(seed) {
  CHECK_GT(options.initial_delay.count(), 0);
  CHECK_LE(options.initial_delay.count(), options.max_delay.count());
  CHECK(options.multiplier >= 1.0) << options.multiplier;
  CHECK(options.jitter >= 0.0 && options.jitter <= 1.0) << options.jitter;
}

std::chrono::nanoseconds Backoff::NextDelay() {
  const double initial = static_cast<double>(options_.initial_delay.count());
  const double cap = static_cast<double>(options_.max_delay.count());
  // Past ~64 doublings the cap has long been reached; keep the exponent bounded.
  const double grown = initial * std::pow(options_.multiplier, std::min(attempts_, 64));
  const double base = std::min(cap, grown);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double delay = base * (1.0 - options_.jitter * unit(rng_));
  if (attempts_ < 1'000'000) ++attempts_;
  return std::chrono::nanoseconds(static_cast<int64_t>(delay));
}

std::chrono::nanoseconds Backoff::Wait(base::Clock* clock) {
  std::chrono::nanoseconds delay = NextDelay();
  clock->SleepFor(delay);
  return delay;
}

}  // namespace fedec::net
