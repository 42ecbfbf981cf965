#include "common/base/stats.h"

#include <chrono>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

// Every expected value below is a small sum of halves, tenths or of the inputs themselves;
// the tolerance covers one rounding of the interpolation's product (values up to 100, so
// well under 1e-12), whatever the compiler contracts.
constexpr double kTol = 1e-12;

TEST(Quantile, InterpolatesBetweenOrderStatisticsLikeNumpy) {
  const std::vector<double> v = {4, 1, 3, 2};  // unsorted on purpose
  EXPECT_NEAR(Quantile(v, 0.0), 1.0, kTol);
  EXPECT_NEAR(Quantile(v, 1.0), 4.0, kTol);
  EXPECT_NEAR(Quantile(v, 0.5), 2.5, kTol);   // numpy.quantile([1,2,3,4], 0.5)
  EXPECT_NEAR(Quantile(v, 0.25), 1.75, kTol);  // h = 0.75
  EXPECT_NEAR(Quantile(v, 0.9), 3.7, kTol);    // h = 2.7
}

TEST(Quantile, P95OfOneToHundred) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  EXPECT_NEAR(Quantile(v, 0.95), 95.05, 1e-9);  // numpy.quantile(range(1, 101), 0.95)
}

TEST(Quantile, EmptyIsZeroAndOneValueIsItself) {
  EXPECT_EQ(Quantile({}, 0.5), 0.0);  // exact: no arithmetic happens
  EXPECT_EQ(Quantile({7.25}, 0.95), 7.25);  // exact: lo == hi, the value times 0 added
}

TEST(QuantileDeathTest, RefusesQOutsideUnitInterval) {
  EXPECT_DEATH(Quantile({1, 2}, 1.5), "quantile 1.5 is outside");
  EXPECT_DEATH(Quantile({1, 2}, -0.1), "outside \\[0, 1\\]");
}

TEST(Median, OddCountIsMiddleEvenCountIsMeanOfMiddleTwo) {
  EXPECT_NEAR(Median({5, 1, 3}), 3.0, kTol);
  EXPECT_NEAR(Median({5, 1, 3, 10}), 4.0, kTol);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(Mean, AveragesAndIsZeroWhenEmpty) {
  EXPECT_NEAR(Mean({1, 2, 3, 6}), 3.0, kTol);
  EXPECT_EQ(Mean({}), 0.0);
}

TEST(SecondsSince, ReadsTheInjectedClock) {
  FakeClock clock;
  const std::chrono::nanoseconds start = clock.Now();
  EXPECT_EQ(SecondsSince(start, clock), 0.0);  // exact: a zero duration
  clock.Advance(std::chrono::milliseconds(1500));
  EXPECT_NEAR(SecondsSince(start, clock), 1.5, kTol);
}

TEST(SecondsSince, SteadyClockIsNonNegative) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_GE(SecondsSince(start), 0.0);
}

}  // namespace
}  // namespace fedec::base
