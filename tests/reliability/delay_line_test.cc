#include "tests/reliability/delay_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace fedec::reliability {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

TEST(DelayLine, HoldsBytesForExactlyTheMeanWithoutJitter) {
  base::FakeClock clock;
  DelayLine line({milliseconds(50), microseconds(0)}, 1, &clock);
  line.Push("abc");
  EXPECT_EQ(line.TimeToNext(), nanoseconds(milliseconds(50)));
  clock.Advance(milliseconds(50) - microseconds(1));
  EXPECT_EQ(line.PopDue(), "");
  EXPECT_EQ(line.buffered_bytes(), 3u);
  clock.Advance(microseconds(1));
  EXPECT_EQ(line.TimeToNext(), nanoseconds(0));
  EXPECT_EQ(line.PopDue(), "abc");
  EXPECT_TRUE(line.empty());
  EXPECT_EQ(line.TimeToNext(), std::nullopt);
}

// Isolated pieces (each released before the next is pushed) see exactly their draw.
TEST(DelayLine, IsolatedPiecesAreDelayedWithinMeanPlusOrMinusJitterAndSpreadOverIt) {
  base::FakeClock clock;
  DelayLine line({milliseconds(50), milliseconds(10)}, 7, &clock);
  std::vector<int64_t> delays_us;
  for (int i = 0; i < 2000; ++i) {
    line.Push("x");
    const nanoseconds delay = *line.TimeToNext();
    clock.Advance(delay - nanoseconds(1));
    ASSERT_EQ(line.PopDue(), "") << "released before its delay, piece " << i;
    clock.Advance(nanoseconds(1));
    ASSERT_EQ(line.PopDue(), "x");
    delays_us.push_back(std::chrono::duration_cast<microseconds>(delay).count());
  }
  const auto [lo, hi] = std::minmax_element(delays_us.begin(), delays_us.end());
  EXPECT_GE(*lo, 40'000);
  EXPECT_LE(*hi, 60'000);
  // Uniform over the whole range: both tails are reached (deterministic for the seed).
  EXPECT_LT(*lo, 41'000);
  EXPECT_GT(*hi, 59'000);
  double mean = 0;
  for (int64_t d : delays_us) mean += static_cast<double>(d) / delays_us.size();
  EXPECT_NEAR(mean, 50'000, 500);
}

// A stream of pieces 1 ms apart with 10 ms of jitter: draws cross, the line must not.
TEST(DelayLine, KeepsByteOrderWhenDrawsWouldReorder) {
  base::FakeClock clock;
  DelayLine line({milliseconds(50), milliseconds(10)}, 3, &clock);
  std::string sent, received;
  std::vector<nanoseconds> pushed_at;
  for (int i = 0; i < 500; ++i) {
    std::string piece(static_cast<size_t>(1 + i % 7), static_cast<char>('a' + i % 26));
    piece += std::to_string(i);
    sent += piece;
    line.Push(piece);
    clock.Advance(milliseconds(1));
    received += line.PopDue();
  }
  EXPECT_FALSE(received.empty());  // The line flows while pieces keep arriving.
  while (!line.empty()) {
    clock.Advance(*line.TimeToNext());
    received += line.PopDue();
  }
  EXPECT_EQ(received, sent);
}

TEST(DelayLine, NothingLeavesBeforeMeanMinusJitter) {
  base::FakeClock clock;
  DelayLine line({milliseconds(50), milliseconds(10)}, 11, &clock);
  line.Push("first");
  clock.Advance(milliseconds(40) - microseconds(1));
  EXPECT_EQ(line.PopDue(), "");
  clock.Advance(milliseconds(20) + microseconds(1));
  EXPECT_EQ(line.PopDue(), "first");
}

TEST(DelayLine, CountsBufferedBytesAndIgnoresEmptyPushes) {
  base::FakeClock clock;
  DelayLine line({milliseconds(5), microseconds(0)}, 1, &clock);
  line.Push("");
  EXPECT_TRUE(line.empty());
  line.Push("12345");
  clock.Advance(milliseconds(1));
  line.Push("678");
  EXPECT_EQ(line.buffered_bytes(), 8u);
  clock.Advance(milliseconds(4));
  EXPECT_EQ(line.PopDue(), "12345");
  EXPECT_EQ(line.buffered_bytes(), 3u);
  clock.Advance(milliseconds(1));
  EXPECT_EQ(line.PopDue(), "678");
  EXPECT_EQ(line.buffered_bytes(), 0u);
}

}  // namespace
}  // namespace fedec::reliability
