#include "server/cluster_aggregator.h"

#include <cmath>

#include "common/base/check.h"
#include "common/fl/robust_aggregation.h"
#include "common/fl/update_validation.h"
#include "fmt/format.h"

namespace fedec::server {

StatusOr<AggregationRule> ParseAggregationRule(std::string_view name) {
  if (name == "mean") return AggregationRule::kMean;
  if (name == "median") return AggregationRule::kMedian;
  if (name == "trimmed_mean") return AggregationRule::kTrimmedMean;
  return InvalidArgumentError(fmt::format(
      "aggregation rule '{}' is not one of mean, median, trimmed_mean", name));
}

std::string_view AggregationRuleName(AggregationRule rule) {
  switch (rule) {
    case AggregationRule::kMean: return "mean";
    case AggregationRule::kMedian: return "median";
    case AggregationRule::kTrimmedMean: return "trimmed_mean";
  }
  return "?";
}

int64_t AggregationMemoryBytes(AggregationRule rule, int64_t models, int64_t model_bytes) {
  // The mean: a double per coordinate. The robust rules: every model plus the output.
  if (rule == AggregationRule::kMean) return 2 * model_bytes;
  return (models + 1) * model_bytes;
}

ClusterAggregator::ClusterAggregator(const tensor::ModelState& reference,
                                     const AggregationOptions& options)
    : options_(options) {
  CHECK_OK(reference.CheckWellFormed());
  CHECK(options.trim_fraction >= 0 && options.trim_fraction < 0.5);
  if (options.rule == AggregationRule::kMean) {
    mean_ = std::make_unique<fl::WeightedAverager>(reference, options.clip_delta_l2_norm);
  } else {
    reference_ = reference;
    if (options.clip_delta_l2_norm == 0) {
      for (tensor::NamedTensor& t : reference_.tensors) {
        t.values.clear();  // Only the layout is needed.
        t.values.shrink_to_fit();
      }
    }
  }
}

Status ClusterAggregator::Add(tensor::ModelState model, double weight) {
  if (mean_) {
    RETURN_IF_ERROR(mean_->Add(model, weight));
    ++count_;
    clipped_count_ = mean_->clipped_count();
    return OkStatus();
  }
  if (!(weight > 0) || !std::isfinite(weight)) {
    return InvalidArgumentError(fmt::format("aggregation weight {} must be finite and > 0",
                                            weight));
  }
  RETURN_IF_ERROR(reference_.CheckSameLayout(model).WithContext(
      fmt::format("{} aggregation", AggregationRuleName(options_.rule))));
  RETURN_IF_ERROR(model.CheckWellFormed());
  if (options_.clip_delta_l2_norm > 0) {
    const double norm = fl::DeltaL2Norm(model, reference_);
    if (norm > options_.clip_delta_l2_norm) {
      const double scale = options_.clip_delta_l2_norm / norm;
      for (size_t t = 0; t < model.tensors.size(); ++t) {
        std::vector<float>& v = model.tensors[t].values;
        const std::vector<float>& ref = reference_.tensors[t].values;
        for (size_t i = 0; i < v.size(); ++i) {
          v[i] = static_cast<float>(ref[i] + scale * (static_cast<double>(v[i]) - ref[i]));
        }
      }
      ++clipped_count_;
    }
  }
  held_.push_back(std::move(model));
  ++count_;
  return OkStatus();
}

StatusOr<tensor::ModelState> ClusterAggregator::Result() const {
  if (count_ == 0) return FailedPreconditionError("aggregation: no model was added");
  if (mean_) return mean_->Result();
  std::vector<const tensor::ModelState*> models;
  models.reserve(held_.size());
  for (const tensor::ModelState& m : held_) models.push_back(&m);
  if (options_.rule == AggregationRule::kMedian) return fl::CoordinateWiseMedian(models);
  return fl::CoordinateWiseTrimmedMean(models, options_.trim_fraction);
}

}  // namespace fedec::server
