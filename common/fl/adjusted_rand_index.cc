#include "common/fl/adjusted_rand_index.h"

#include <cstdint>
#include <map>
#include <utility>

#include "fmt/format.h"

namespace fedec::fl {

StatusOr<double> AdjustedRandIndex(std::span<const int> labels_true,
                                   std::span<const int> labels_pred) {
  if (labels_true.size() != labels_pred.size()) {
    return InvalidArgumentError(fmt::format("adjusted Rand index of {} vs {} labels",
                                            labels_true.size(), labels_pred.size()));
  }
  std::map<std::pair<int, int>, int64_t> contingency;
  std::map<int, int64_t> rows;
  std::map<int, int64_t> cols;
  for (size_t i = 0; i < labels_true.size(); ++i) {
    ++contingency[{labels_true[i], labels_pred[i]}];
    ++rows[labels_true[i]];
    ++cols[labels_pred[i]];
  }
  // Pair counts reach n^2 (1e10 for n = 1e5); products of two need more than 64 bits.
  using Wide = __int128;
  auto sum_squares = [](const auto& counts) {
    Wide s = 0;
    for (const auto& [key, c] : counts) s += static_cast<Wide>(c) * c;
    return s;
  };
  const Wide n = static_cast<Wide>(labels_true.size());
  const Wide cells = sum_squares(contingency);
  const Wide tp = cells - n;
  const Wide fp = sum_squares(cols) - cells;
  const Wide fn = sum_squares(rows) - cells;
  const Wide tn = n * n - fp - fn - cells;
  if (fn == 0 && fp == 0) return 1.0;
  const Wide numerator = 2 * (tp * tn - fn * fp);
  const Wide denominator = (tp + fn) * (fn + tn) + (tp + fp) * (fp + tn);
  return static_cast<double>(static_cast<long double>(numerator) /
                             static_cast<long double>(denominator));
}

}  // namespace fedec::fl
