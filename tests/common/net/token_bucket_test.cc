#include "common/net/token_bucket.h"

#include <gtest/gtest.h>

#include <chrono>

namespace fedec::net {
namespace {

using std::chrono::nanoseconds;
using std::chrono::seconds;

TEST(TokenBucket, StartsFullSoTheFirstBurstIsFree) {
  base::FakeClock clock;
  TokenBucket bucket(12e6, 64 * 1024, &clock);
  EXPECT_EQ(bucket.Reserve(64 * 1024), nanoseconds(0));
  EXPECT_GT(bucket.Reserve(1), nanoseconds(0));
}

TEST(TokenBucket, WaitIsTheDebtAtTheRate) {
  base::FakeClock clock;
  TokenBucket bucket(8e6, 1000, &clock);  // 1 byte per microsecond.
  EXPECT_EQ(bucket.Reserve(1000), nanoseconds(0));
  EXPECT_EQ(bucket.Reserve(500), std::chrono::microseconds(500));
  EXPECT_EQ(bucket.Reserve(500), std::chrono::microseconds(1000));
}

TEST(TokenBucket, RefillsWithTimeButNeverAboveTheBurst) {
  base::FakeClock clock;
  TokenBucket bucket(8e6, 1000, &clock);
  bucket.Reserve(1000);
  clock.Advance(std::chrono::microseconds(400));
  EXPECT_NEAR(bucket.TokensNow(), 400, 1e-6);
  clock.Advance(seconds(100));
  EXPECT_NEAR(bucket.TokensNow(), 1000, 1e-6);
}

// A long transfer through Acquire on a fake clock: total time = (bytes - burst) / rate,
// to well within 0.1 %, and never faster.
TEST(TokenBucket, LongTransferRunsAtTheSetRate) {
  base::FakeClock clock;
  const double rate_bits_per_s = 12e6;
  TokenBucket bucket(rate_bits_per_s, 64 * 1024, &clock);
  const int64_t total = 20'000'000, piece = 16 * 1024;
  const auto start = clock.Now();
  for (int64_t sent = 0; sent < total; sent += piece) bucket.Acquire(std::min(piece, total - sent));
  const double seconds_taken = std::chrono::duration<double>(clock.Now() - start).count();
  const double expected = (total - 64 * 1024) * 8 / rate_bits_per_s;
  EXPECT_NEAR(seconds_taken, expected, expected * 1e-3);
}

// RELIABILITY.md F1: in any window after the first, bytes granted <= burst + rate * T.
TEST(TokenBucket, NoWindowExceedsBurstPlusRateTimesLength) {
  base::FakeClock clock;
  TokenBucket bucket(1e6, 4096, &clock);  // 125 kB/s.
  std::vector<std::pair<double, int64_t>> grants;  // (time s, bytes)
  for (int i = 0; i < 2000; ++i) {
    bucket.Acquire(1000);
    grants.push_back({std::chrono::duration<double>(clock.Now()).count(), 1000});
    if (i % 7 == 0) clock.Advance(std::chrono::milliseconds(3));  // Idle gaps refill.
  }
  for (size_t a = 0; a < grants.size(); a += 97) {
    int64_t bytes = 0;
    for (size_t b = a; b < grants.size(); ++b) {
      bytes += grants[b].second;
      const double window = grants[b].first - grants[a].first;
      ASSERT_LE(bytes, 4096 + 1000 + 125000.0 * window + 1e-6) << a << " " << b;
    }
  }
}

}  // namespace
}  // namespace fedec::net
