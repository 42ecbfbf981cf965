#include "robot/retry_policy.h"

#include <chrono>

#include "common/base/clock.h"
#include "gtest/gtest.h"

namespace fedec::robot {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

// Attempts a robot whose every update is refused makes in `span` of fake time, as the
// daemon's loop runs: connect (which succeeds), upload, get refused, wait.
int RefusedAttemptsWithin(RetryPolicy& policy, base::FakeClock& clock, nanoseconds span) {
  const nanoseconds end = clock.Now() + span;
  int attempts = 0;
  while (clock.Now() < end) {
    policy.OnConnected();
    ++attempts;
    Pause(&clock, policy.NextDelay(Failure::kRefused), [] {}, [] { return false; });
  }
  return attempts;
}

TEST(RetryPolicy, RefusalsBackOffExponentiallyWithJitterUpToTenMinutes) {
  RetryPolicy policy(/*seed=*/3);
  double bound_s = 10;
  for (int i = 0; i < 12; ++i) {
    const double d = std::chrono::duration<double>(policy.NextDelay(Failure::kRefused)).count();
    EXPECT_GE(d, 0.5 * bound_s) << "attempt " << i;
    EXPECT_LE(d, bound_s) << "attempt " << i;
    bound_s = std::min(600.0, 2 * bound_s);
  }
  EXPECT_EQ(policy.refusals_in_a_row(), 12);
}

TEST(RetryPolicy, ReconnectingDoesNotResetTheRefusalBackoff) {
  RetryPolicy policy(/*seed=*/5);
  base::FakeClock clock;
  // Delays 10, 20, ..., 600, 600 s (each minus up to half as jitter): between 10 and 17
  // attempts in an hour, where one reset by each reconnect would allow thousands.
  const int attempts = RefusedAttemptsWithin(policy, clock, std::chrono::hours(1));
  EXPECT_GE(attempts, 10);
  EXPECT_LE(attempts, 17);
}

TEST(RetryPolicy, AnAcceptedUploadStartsTheRefusalBackoffAgain) {
  RetryPolicy policy(/*seed=*/7);
  for (int i = 0; i < 6; ++i) policy.NextDelay(Failure::kRefused);
  EXPECT_GT(policy.NextDelay(Failure::kRefused), seconds(300));
  policy.OnAccepted();
  EXPECT_EQ(policy.refusals_in_a_row(), 0);
  EXPECT_LE(policy.NextDelay(Failure::kRefused), seconds(10));
}

TEST(RetryPolicy, UnreachableServerKeepsItsOwnShortBackoffResetByConnecting) {
  RetryPolicy policy(/*seed=*/9);
  for (int i = 0; i < 5; ++i) policy.NextDelay(Failure::kRefused);
  EXPECT_LE(policy.NextDelay(Failure::kUnreachable), milliseconds(200));
  EXPECT_LE(policy.NextDelay(Failure::kUnreachable), milliseconds(400));
  EXPECT_GT(policy.NextDelay(Failure::kUnreachable), milliseconds(200));
  policy.OnConnected();
  EXPECT_LE(policy.NextDelay(Failure::kUnreachable), milliseconds(200));
  EXPECT_EQ(policy.refusals_in_a_row(), 5) << "connecting leaves the refusals alone";
}

TEST(RetryPolicy, PauseSleepsInSlicesPingingEachAndStopsOnShutdown) {
  base::FakeClock clock;
  int pings = 0;
  nanoseconds slept = Pause(&clock, milliseconds(10500), [&] { ++pings; }, [] { return false; });
  EXPECT_EQ(slept, milliseconds(10500));
  EXPECT_EQ(clock.total_slept(), milliseconds(10500));
  EXPECT_EQ(pings, 11) << "10 whole slices of 1 s and the 0.5 s rest";
  pings = 0;
  slept = Pause(&clock, seconds(600), [&] { ++pings; }, [&] { return pings == 3; });
  EXPECT_EQ(slept, seconds(3)) << "a shutdown ends a 10 min wait within one slice";
}

}  // namespace
}  // namespace fedec::robot
