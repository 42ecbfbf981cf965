#include "common/net/token_bucket.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::net {

TokenBucket::TokenBucket(double rate_bits_per_s, int64_t burst_bytes, base::Clock* clock)
    : rate_bytes_per_ns_(rate_bits_per_s / 8e9),
      burst_bytes_(burst_bytes),
      clock_(clock),
      tokens_(static_cast<double>(burst_bytes)),
      last_refill_(clock->Now()) {
  CHECK(rate_bits_per_s > 0) << rate_bits_per_s;
  CHECK_GT(burst_bytes, 0);
}

void TokenBucket::RefillLocked(std::chrono::nanoseconds now) {
  if (now <= last_refill_) return;
  const double gained = static_cast<double>((now - last_refill_).count()) * rate_bytes_per_ns_;
  tokens_ = std::min(static_cast<double>(burst_bytes_), tokens_ + gained);
  last_refill_ = now;
}

std::chrono::nanoseconds TokenBucket::Reserve(int64_t bytes) {
  CHECK_GT(bytes, 0);
  CHECK_LE(bytes, burst_bytes_);
  std::lock_guard<std::mutex> lock(mu_);
  RefillLocked(clock_->Now());
  tokens_ -= static_cast<double>(bytes);
  if (tokens_ >= 0) return std::chrono::nanoseconds(0);
  return std::chrono::nanoseconds(static_cast<int64_t>(std::ceil(-tokens_ / rate_bytes_per_ns_)));
}

void TokenBucket::Acquire(int64_t bytes) {
  std::chrono::nanoseconds wait = Reserve(bytes);
  if (wait.count() > 0) clock_->SleepFor(wait);
}

double TokenBucket::TokensNow() {
  std::lock_guard<std::mutex> lock(mu_);
  RefillLocked(clock_->Now());
  return tokens_;
}

}  // namespace fedec::net
