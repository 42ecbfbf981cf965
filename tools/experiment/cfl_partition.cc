#include "tools/experiment/cfl_partition.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fmt/format.h"

namespace fedec::experiment {
namespace {

double Dot(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += static_cast<double>(a[i]) * b[i];
  return sum;
}

// Complete linkage: the largest distance between members of the two groups.
double Linkage(const std::vector<std::vector<double>>& s, const std::vector<int>& a,
               const std::vector<int>& b) {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i : a) {
    for (int j : b) worst = std::max(worst, -s[i][j]);
  }
  return worst;
}

}  // namespace

std::vector<float> FlatParameters(const tensor::ModelState& update) {
  std::vector<float> flat;
  for (const tensor::NamedTensor& t : update.tensors) {
    if (t.is_parameter) flat.insert(flat.end(), t.values.begin(), t.values.end());
  }
  return flat;
}

UpdateNorms ComputeUpdateNorms(const std::vector<std::vector<float>>& updates) {
  UpdateNorms norms;
  std::vector<double> mean(updates.front().size(), 0.0);
  for (const std::vector<float>& u : updates) {
    norms.max_update_norm = std::max(norms.max_update_norm, std::sqrt(Dot(u, u)));
    for (size_t i = 0; i < u.size(); ++i) mean[i] += u[i];
  }
  double sq = 0;
  const double n = static_cast<double>(updates.size());
  for (double m : mean) sq += (m / n) * (m / n);
  norms.mean_update_norm = std::sqrt(sq);
  return norms;
}

std::vector<std::vector<double>> CosineSimilarities(
    const std::vector<std::vector<float>>& updates) {
  const size_t n = updates.size();
  std::vector<double> norm(n);
  for (size_t i = 0; i < n; ++i) norm[i] = std::sqrt(Dot(updates[i], updates[i]));
  std::vector<std::vector<double>> s(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) {
    s[i][i] = 1;
    for (size_t j = i + 1; j < n; ++j) {
      const double denom = norm[i] * norm[j];
      s[i][j] = s[j][i] = denom > 0 ? Dot(updates[i], updates[j]) / denom : 0.0;
    }
  }
  return s;
}

StatusOr<std::array<std::vector<int>, 2>> Bipartition(
    const std::vector<std::vector<double>>& similarity) {
  const size_t n = similarity.size();
  if (n < 2) return InvalidArgumentError(fmt::format("bipartition of {} point(s)", n));
  for (const auto& row : similarity) {
    if (row.size() != n) {
      return InvalidArgumentError(
          fmt::format("similarity matrix row of {} entries, expected {}", row.size(), n));
    }
  }
  std::vector<std::vector<int>> groups;
  for (size_t i = 0; i < n; ++i) groups.push_back({static_cast<int>(i)});
  while (groups.size() > 2) {
    size_t best_a = 0, best_b = 1;
    double best = std::numeric_limits<double>::infinity();
    for (size_t a = 0; a < groups.size(); ++a) {
      for (size_t b = a + 1; b < groups.size(); ++b) {
        const double d = Linkage(similarity, groups[a], groups[b]);
        if (d < best) best = d, best_a = a, best_b = b;
      }
    }
    groups[best_a].insert(groups[best_a].end(), groups[best_b].begin(), groups[best_b].end());
    std::sort(groups[best_a].begin(), groups[best_a].end());
    groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(best_b));
  }
  return std::array<std::vector<int>, 2>{groups[0], groups[1]};
}

bool ShouldSplit(const UpdateNorms& norms, int members, double split_ratio, int min_members) {
  return members > min_members && norms.max_update_norm > 0 &&
         norms.mean_update_norm < split_ratio * norms.max_update_norm;
}

}  // namespace fedec::experiment
