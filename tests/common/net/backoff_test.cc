#include "common/net/backoff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace fedec::net {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

BackoffOptions Options(double jitter) {
  BackoffOptions o;
  o.initial_delay = milliseconds(100);
  o.max_delay = milliseconds(1000);
  o.multiplier = 2;
  o.jitter = jitter;
  return o;
}

TEST(Backoff, WithoutJitterDoublesUpToTheCap) {
  Backoff b(Options(0), 1);
  std::vector<int64_t> ms;
  for (int i = 0; i < 6; ++i) ms.push_back(std::chrono::duration_cast<milliseconds>(b.NextDelay()).count());
  EXPECT_EQ(ms, (std::vector<int64_t>{100, 200, 400, 800, 1000, 1000}));
}

TEST(Backoff, JitterStaysWithinItsFraction) {
  Backoff b(Options(0.5), 7);
  for (int i = 0; i < 200; ++i) {
    const double base = std::min(1000.0, 100.0 * std::pow(2.0, std::min(i, 10)));
    const double d = std::chrono::duration<double, std::milli>(b.NextDelay()).count();
    ASSERT_GE(d, base * 0.5 - 1e-6);
    ASSERT_LE(d, base + 1e-6);
  }
}

TEST(Backoff, JitterSpreadsRobotsApart) {
  std::set<int64_t> first_delays;
  for (uint64_t seed = 0; seed < 50; ++seed) first_delays.insert(Backoff(Options(0.5), seed).NextDelay().count());
  EXPECT_GT(first_delays.size(), 45u);
}

TEST(Backoff, ResetStartsOverAtTheInitialDelay) {
  Backoff b(Options(0), 1);
  for (int i = 0; i < 5; ++i) b.NextDelay();
  b.Reset();
  EXPECT_EQ(b.attempts(), 0);
  EXPECT_EQ(b.NextDelay(), milliseconds(100));
}

TEST(Backoff, SameSeedGivesTheSameDelays) {
  Backoff a(Options(0.5), 42), b(Options(0.5), 42);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(a.NextDelay(), b.NextDelay());
}

TEST(Backoff, WaitSleepsOnTheInjectedClock) {
  base::FakeClock clock;
  Backoff b(Options(0), 1);
  nanoseconds total{0};
  for (int i = 0; i < 1000; ++i) total += b.Wait(&clock);  // Never overflows, never sleeps.
  EXPECT_EQ(clock.total_slept(), total);
  EXPECT_EQ(b.NextDelay(), milliseconds(1000));
}

}  // namespace
}  // namespace fedec::net
