#include "common/base/clock.h"

#include <chrono>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

TEST(FakeClock, MovesOnlyWhenAdvanced) {
  FakeClock clock(seconds(5));
  EXPECT_EQ(clock.Now(), seconds(5));
  EXPECT_EQ(clock.Now(), seconds(5));
  clock.Advance(milliseconds(250));
  EXPECT_EQ(clock.Now(), seconds(5) + milliseconds(250));
}

TEST(FakeClock, SleepAdvancesInstantlyAndIsCounted) {
  FakeClock clock;
  nanoseconds start = clock.Now();
  clock.SleepFor(seconds(3600));
  EXPECT_EQ(clock.Now() - start, seconds(3600));
  EXPECT_EQ(clock.total_slept(), seconds(3600));
  clock.Advance(seconds(1));
  EXPECT_EQ(clock.total_slept(), seconds(3600)) << "Advance is not sleeping";
  clock.SleepFor(nanoseconds(-5));
  EXPECT_EQ(clock.total_slept(), seconds(3600)) << "negative sleeps are no-ops";
}

TEST(FakeClock, WallTimeFollowsMonotonicTime) {
  FakeClock clock(seconds(0), 1'000'000);
  clock.Advance(milliseconds(1500));
  EXPECT_EQ(clock.WallUnixMs(), 1'001'500);
}

TEST(FakeClock, ConcurrentAdvancesAllCount) {
  FakeClock clock(seconds(0));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) clock.Advance(nanoseconds(1));
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(clock.Now(), nanoseconds(4000));
}

TEST(FakeClockDeathTest, CannotGoBackwards) {
  FakeClock clock;
  EXPECT_DEATH(clock.Advance(nanoseconds(-1)), "cannot go backwards");
}

TEST(RealClock, IsMonotonicAndWallTimeIsRecent) {
  Clock* clock = Clock::Real();
  nanoseconds a = clock->Now();
  nanoseconds b = clock->Now();
  EXPECT_LE(a, b);
  EXPECT_GT(clock->WallUnixMs(), 1'600'000'000'000);  // After 2020.
}

}  // namespace
}  // namespace fedec::base
