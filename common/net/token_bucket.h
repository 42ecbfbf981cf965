// TokenBucket: the throttle of the sending path, a token bucket set in bits per second
// (RocksDB's rate limiter is the model: the clock is injected, so tests never sleep).
//
// The bucket holds at most burst_bytes of tokens (64 KiB by default: RELIABILITY.md notes
// a 1 MB bucket overshoots 12 Mbit/s by 7 % while 64 KiB stays within 0.1 %) and starts
// full. Reserve(n) refills the bucket for the time passed, takes n bytes of tokens and
// returns how long the caller must wait before sending them; the bucket may go into debt
// by at most one request, which is what keeps the long-run rate exact: over any interval
// of length T the bytes granted are at most burst_bytes + rate * T.
//
// Thread-safety: thread-safe (a mutex), so one bucket can pace several connections.
#ifndef FEDEC_COMMON_NET_TOKEN_BUCKET_H_
#define FEDEC_COMMON_NET_TOKEN_BUCKET_H_

#include <chrono>
#include <cstdint>
#include <mutex>

#include "common/base/clock.h"

namespace fedec::net {

inline constexpr int64_t kDefaultBurstBytes = 64 * 1024;
inline constexpr double kDefaultRobotUplinkBitsPerS = 12e6;

class TokenBucket {
 public:
  // REQUIRES: rate_bits_per_s > 0, burst_bytes > 0, clock outlives the bucket.
  TokenBucket(double rate_bits_per_s, int64_t burst_bytes, base::Clock* clock);

  // Takes `bytes` of tokens and returns the wait before they may be sent (zero when the
  // bucket held them). REQUIRES: 0 < bytes <= burst_bytes().
  std::chrono::nanoseconds Reserve(int64_t bytes);
  // Reserve, then sleep on the clock for the wait.
  void Acquire(int64_t bytes);

  double rate_bits_per_s() const { return rate_bytes_per_ns_ * 8e9; }
  int64_t burst_bytes() const { return burst_bytes_; }
  // Tokens held now (negative while in debt), for tests and stats.
  double TokensNow();

 private:
  void RefillLocked(std::chrono::nanoseconds now);

  const double rate_bytes_per_ns_;
  const int64_t burst_bytes_;
  base::Clock* const clock_;
  std::mutex mu_;
  double tokens_;
  std::chrono::nanoseconds last_refill_;
};

}  // namespace fedec::net

#endif  // FEDEC_COMMON_NET_TOKEN_BUCKET_H_
