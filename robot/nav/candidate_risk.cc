#include "robot/nav/candidate_risk.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {

double ActionDistanceSquared(const ControlSequence& a, const ControlSequence& b,
                             const ControlLimits& limits) {
  CHECK_EQ(a.size(), b.size());
  double d = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    d += std::pow((a[t].v_m_per_s - b[t].v_m_per_s) / limits.v_max_m_per_s, 2) +
         std::pow((a[t].omega_rad_per_s - b[t].omega_rad_per_s) / limits.omega_max_rad_per_s, 2);
  }
  return d;
}

std::vector<double> NeighbourhoodRisk(std::span<const ControlSequence> candidates,
                                      std::span<const double> p, const ControlLimits& limits,
                                      int neighbours) {
  CHECK_EQ(p.size(), candidates.size());
  CHECK_GE(neighbours, 0);
  std::vector<double> risk(p.begin(), p.end());
  if (neighbours == 0 || candidates.size() < 2) return risk;
  const size_t n = candidates.size();
  const size_t k = std::min(static_cast<size_t>(neighbours), n - 1);
  std::vector<std::pair<double, size_t>> by_distance;
  by_distance.reserve(n - 1);
  for (size_t i = 0; i < n; ++i) {
    by_distance.clear();
    for (size_t j = 0; j < n; ++j) {
      if (j != i)
        by_distance.emplace_back(ActionDistanceSquared(candidates[i], candidates[j], limits), j);
    }
    std::nth_element(by_distance.begin(), by_distance.begin() + static_cast<long>(k - 1),
                     by_distance.end());
    for (size_t m = 0; m < k; ++m) risk[i] = std::max(risk[i], p[by_distance[m].second]);
  }
  return risk;
}

ControlSequence MppiMean(std::span<const ControlSequence> candidates, std::span<const double> cost,
                         double temperature, std::vector<double>* weights) {
  CHECK(!candidates.empty());
  CHECK_EQ(cost.size(), candidates.size());
  CHECK_GT(temperature, 0.0);
  const double cost_min = *std::min_element(cost.begin(), cost.end());
  std::vector<double> w(candidates.size());
  double total = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    w[i] = std::exp(-(cost[i] - cost_min) / temperature);
    total += w[i];
  }
  ControlSequence mean(candidates.front().size(), Control{0, 0});
  for (size_t i = 0; i < w.size(); ++i) {
    CHECK_EQ(candidates[i].size(), mean.size());
    w[i] /= total;
    for (size_t t = 0; t < mean.size(); ++t) {
      mean[t].v_m_per_s += w[i] * candidates[i][t].v_m_per_s;
      mean[t].omega_rad_per_s += w[i] * candidates[i][t].omega_rad_per_s;
    }
  }
  if (weights) *weights = std::move(w);
  return mean;
}

}  // namespace fedec::robot::nav
