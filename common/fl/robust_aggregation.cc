#include "common/fl/robust_aggregation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "fmt/format.h"

namespace fedec::fl {
namespace {

using Reducer = std::function<float(std::vector<float>&)>;

// Applies `reduce` to the R values of every coordinate.
StatusOr<tensor::ModelState> Reduce(std::span<const tensor::ModelState* const> models,
                                    const Reducer& reduce) {
  if (models.empty()) return InvalidArgumentError("robust aggregation of no models");
  RETURN_IF_ERROR(models[0]->CheckWellFormed());
  for (size_t r = 1; r < models.size(); ++r) {
    if (Status s = models[0]->CheckSameLayout(*models[r]); !s.ok()) {
      return s.WithContext(fmt::format("robust aggregation, model {}", r));
    }
    RETURN_IF_ERROR(models[r]->CheckWellFormed());
  }
  tensor::ModelState out = *models[0];
  std::vector<float> column(models.size());
  for (size_t t = 0; t < out.tensors.size(); ++t) {
    std::vector<float>& values = out.tensors[t].values;
    for (size_t i = 0; i < values.size(); ++i) {
      for (size_t r = 0; r < models.size(); ++r) column[r] = models[r]->tensors[t].values[i];
      values[i] = reduce(column);
    }
  }
  return out;
}

}  // namespace

StatusOr<tensor::ModelState> CoordinateWiseMedian(
    std::span<const tensor::ModelState* const> models) {
  return Reduce(models, [](std::vector<float>& v) {
    const size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + mid, v.end());
    if (v.size() % 2 == 1) return v[mid];
    const float below = *std::max_element(v.begin(), v.begin() + mid);
    return static_cast<float>((static_cast<double>(below) + v[mid]) / 2.0);
  });
}

StatusOr<tensor::ModelState> CoordinateWiseTrimmedMean(
    std::span<const tensor::ModelState* const> models, double trim_fraction) {
  if (!(trim_fraction >= 0.0 && trim_fraction < 0.5)) {
    return InvalidArgumentError(
        fmt::format("trimmed mean: trim fraction {} is not in [0, 0.5)", trim_fraction));
  }
  const size_t cut = static_cast<size_t>(std::floor(trim_fraction * models.size()));
  return Reduce(models, [cut](std::vector<float>& v) {
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (size_t i = cut; i < v.size() - cut; ++i) sum += v[i];
    return static_cast<float>(sum / static_cast<double>(v.size() - 2 * cut));
  });
}

}  // namespace fedec::fl
