#include "common/base/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/base/check.h"

namespace fedec::base {

double Quantile(std::vector<double> values, double q) {
  CHECK(q >= 0 && q <= 1) << "quantile " << q << " is outside [0, 1]";
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double h = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double SecondsSince(std::chrono::nanoseconds start, const Clock& clock) {
  return std::chrono::duration<double>(clock.Now() - start).count();
}

}  // namespace fedec::base
