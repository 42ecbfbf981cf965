#include "tools/nav/collision_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fedec::nav {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json OrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; }

}  // namespace

void CollisionQuality::Add(double p, bool collided) {
  pairs_.emplace_back(p, collided);
  if (collided) ++positives_;
}

double CollisionQuality::Auc() const {
  const int64_t neg = negatives();
  if (positives_ == 0 || neg == 0) return kNaN;
  std::vector<std::pair<double, bool>> sorted = pairs_;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  // Mann-Whitney U: the sum of the positives' mid-ranks.
  double rank_sum = 0;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j < sorted.size() && sorted[j].first == sorted[i].first) ++j;
    const double mid_rank = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j));
    for (size_t k = i; k < j; ++k) {
      if (sorted[k].second) rank_sum += mid_rank;
    }
    i = j;
  }
  const double pos = static_cast<double>(positives_);
  return (rank_sum - pos * (pos + 1) / 2) / (pos * static_cast<double>(neg));
}

double CollisionQuality::Precision(double threshold) const {
  int64_t flagged = 0, hits = 0;
  for (const auto& [p, c] : pairs_) {
    if (p >= threshold) {
      ++flagged;
      if (c) ++hits;
    }
  }
  return flagged ? static_cast<double>(hits) / static_cast<double>(flagged) : kNaN;
}

double CollisionQuality::Recall(double threshold) const {
  if (positives_ == 0) return kNaN;
  int64_t hits = 0;
  for (const auto& [p, c] : pairs_) hits += (c && p >= threshold) ? 1 : 0;
  return static_cast<double>(hits) / static_cast<double>(positives_);
}

double CollisionQuality::MeanP(bool collided) const {
  double sum = 0;
  int64_t n = 0;
  for (const auto& [p, c] : pairs_) {
    if (c == collided) {
      sum += p;
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : kNaN;
}

nlohmann::json CollisionQuality::ToJson() const {
  const double n = static_cast<double>(pairs_.size());
  return {{"pairs", pairs_.size()},
          {"positives", positives_},
          {"positive_rate", OrNull(n > 0 ? static_cast<double>(positives_) / n : kNaN)},
          {"auc", OrNull(Auc())},
          {"precision_at_0_5", OrNull(Precision(0.5))},
          {"recall_at_0_5", OrNull(Recall(0.5))},
          {"mean_p_collided", OrNull(MeanP(true))},
          {"mean_p_free", OrNull(MeanP(false))}};
}

}  // namespace fedec::nav
