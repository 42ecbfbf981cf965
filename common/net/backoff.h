// Backoff: capped exponential delays with jitter between reconnection attempts (ZeroMQ's
// reconnect_ivl / reconnect_ivl_max is the model), so that a fleet whose server comes back
// does not reconnect in lockstep (RELIABILITY.md C7).
//
// Attempt n (from 0) waits a delay drawn uniformly from [(1 - jitter) * b, b] where
// b = min(max_delay, initial_delay * multiplier^n). Reset() after a success starts again
// at attempt 0. The random source is seeded, so tests are deterministic.
//
// Thread-safety: not thread-safe; one per connection loop.
#ifndef FEDEC_COMMON_NET_BACKOFF_H_
#define FEDEC_COMMON_NET_BACKOFF_H_

#include <chrono>
#include <cstdint>
#include <random>

#include "common/base/clock.h"

namespace fedec::net {

struct BackoffOptions {
  std::chrono::nanoseconds initial_delay = std::chrono::milliseconds(200);
  std::chrono::nanoseconds max_delay = std::chrono::seconds(30);
  double multiplier = 2.0;
  double jitter = 0.5;  // Fraction of the delay that is random, in [0, 1].
};

class Backoff {
 public:
  // REQUIRES: 0 < initial_delay <= max_delay, multiplier >= 1, 0 <= jitter <= 1.
  explicit Backoff(const BackoffOptions& options, uint64_t seed = std::random_device{}());

  // The delay before the next attempt; advances the attempt count.
  std::chrono::nanoseconds NextDelay();
  // Sleeps for NextDelay() on `clock` and returns the delay slept.
  std::chrono::nanoseconds Wait(base::Clock* clock);
  void Reset() { attempts_ = 0; }
  int attempts() const { return attempts_; }

 private:
  BackoffOptions options_;
  std::mt19937_64 rng_;
  int attempts_ = 0;
};

}  // namespace fedec::net

#endif  // FEDEC_COMMON_NET_BACKOFF_H_
