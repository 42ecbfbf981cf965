// Small statistics for measurements: quantiles, the median, the mean and elapsed seconds,
// one definition shared by the product (timings the daemons log) and the evaluation (the
// benches, the experiment and the reliability suite), so that a "median" or a "p95" means
// the same thing in every JSON report.
//
// Quantile is the linear interpolation between order statistics (Hyndman & Fan's type 7,
// the default of numpy.quantile and of R): with the n values sorted as x_0 <= ... <= x_{n-1}
// and h = q (n - 1), it is x_floor(h) + (h - floor(h)) (x_ceil(h) - x_floor(h)). So the
// median of an even count is the mean of the two middle values, Quantile(v, 0) the minimum
// and Quantile(v, 1) the maximum. An empty input gives 0: a report of nothing measured
// (callers that must tell "none" from 0 check emptiness themselves).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_BASE_STATS_H_
#define FEDEC_COMMON_BASE_STATS_H_

#include <chrono>
#include <vector>

#include "common/base/clock.h"

namespace fedec::base {

// The q-quantile of `values` (taken by value: it is sorted in place).
// REQUIRES: 0 <= q <= 1.
double Quantile(std::vector<double> values, double q);

// Quantile(values, 0.5).
double Median(std::vector<double> values);

// The arithmetic mean; 0 for an empty input.
double Mean(const std::vector<double>& values);

// Seconds from `start` to now on the steady clock.
double SecondsSince(std::chrono::steady_clock::time_point start);

// Seconds from `start` (a reading of clock.Now()) to clock.Now(): the same on a FakeClock.
double SecondsSince(std::chrono::nanoseconds start, const Clock& clock);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_STATS_H_
