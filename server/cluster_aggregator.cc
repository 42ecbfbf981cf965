#include "server/cluster_aggregator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <thread>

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

void ParallelFor(int threads, size_t n, const std::function<void(size_t)>& work) {
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t i = next++; i < n; i = next++) work(i);
  };
  std::vector<std::thread> pool;
  const size_t extra = std::min<size_t>(n, static_cast<size_t>(std::max(threads, 1))) - (n > 0);
  for (size_t t = 0; t < extra; ++t) pool.emplace_back(run);
  run();
  for (std::thread& t : pool) t.join();
}

ClusterAggregator::ClusterAggregator(const tensor::ModelState& reference,
                                     const AggregationOptions& options)
    : options_(options), reference_(reference) {
  CHECK_OK(reference.CheckWellFormed());
  CHECK(options.trim_fraction >= 0 && options.trim_fraction < 0.5);
  if (options.rule == AggregationRule::kMean) {
    for (const tensor::NamedTensor& t : reference_.tensors) sums_.emplace_back(t.values.size(), 0.0);
  }
  if (options.clip_delta_l2_norm == 0) {
    for (tensor::NamedTensor& t : reference_.tensors) {
      t.values.clear();  // Only the layout is needed.
      t.values.shrink_to_fit();
    }
  }
}

StatusOr<double> ClusterAggregator::PrepareMean(const tensor::ModelState& model, double weight) {
  if (!(weight > 0) || !std::isfinite(weight)) {
    return InvalidArgumentError(fmt::format("averaging weight {} must be finite and > 0",
                                            weight));
  }
  RETURN_IF_ERROR(reference_.CheckSameLayout(model).WithContext("mean aggregation"));
  RETURN_IF_ERROR(model.CheckWellFormed());
  double scale = 1.0;  // The factor applied to the delta when clipping.
  if (options_.clip_delta_l2_norm > 0) {
    const double norm = fl::DeltaL2Norm(model, reference_);
    if (norm > options_.clip_delta_l2_norm) {
      scale = options_.clip_delta_l2_norm / norm;
      ++clipped_count_;
    }
  }
  total_weight_ += weight;
  ++count_;
  return scale;
}

void ClusterAggregator::AccumulateSlice(size_t t, int64_t begin, int64_t end,
                                        const tensor::ModelState& model, double weight,
                                        double scale) {
  const float* v = model.tensors[t].values.data() + begin;
  double* sum = sums_[t].data() + begin;
  if (scale == 1.0) {
    fl::AccumulateScaled(v, end - begin, weight, sum);
    return;
  }
  // w * (ref + scale * (x - ref)) = w * scale * x + w * (1 - scale) * ref.
  const float* ref = reference_.tensors[t].values.data() + begin;
  fl::AccumulateScaled(v, end - begin, weight * scale, sum);
  fl::AccumulateScaled(ref, end - begin, weight * (1 - scale), sum);
}

std::vector<Status> AccumulateMeans(const std::vector<MeanInput>& inputs, int threads) {
  std::vector<Status> statuses(inputs.size());
  std::vector<double> scales(inputs.size(), 0);
  // Checks and clip factors first (in order: they count), then the sums by slice.
  std::map<ClusterAggregator*, std::vector<size_t>> by_cluster;
  for (size_t i = 0; i < inputs.size(); ++i) {
    CHECK(inputs[i].aggregator->is_mean());
    StatusOr<double> scale = inputs[i].aggregator->PrepareMean(*inputs[i].model, inputs[i].weight);
    statuses[i] = scale.status();
    if (scale.ok()) scales[i] = *scale, by_cluster[inputs[i].aggregator].push_back(i);
  }
  struct Slice {
    ClusterAggregator* aggregator;
    size_t tensor;
    int64_t begin, end;
  };
  std::vector<Slice> slices;
  for (const auto& [aggregator, members] : by_cluster) {
    for (size_t t = 0; t < aggregator->sums_.size(); ++t) {
      const int64_t n = static_cast<int64_t>(aggregator->sums_[t].size());
      for (int64_t b = 0; b < n; b += kSliceElements) {
        slices.push_back({aggregator, t, b, std::min(n, b + kSliceElements)});
      }
    }
  }
  ParallelFor(threads, slices.size(), [&](size_t k) {
    const Slice& s = slices[k];
    for (size_t i : by_cluster.at(s.aggregator)) {
      s.aggregator->AccumulateSlice(s.tensor, s.begin, s.end, *inputs[i].model,
                                    inputs[i].weight, scales[i]);
    }
  });
  return statuses;
}

Status ClusterAggregator::Add(tensor::ModelState model, double weight) {
  if (is_mean()) {
    return AccumulateMeans({MeanInput{this, &model, weight}}, /*threads=*/1)[0];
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
  if (is_mean()) {
    tensor::ModelState out = reference_;
    for (size_t t = 0; t < out.tensors.size(); ++t) {
      std::vector<float>& v = out.tensors[t].values;
      v.resize(sums_[t].size());
      for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(sums_[t][i] / total_weight_);
    }
    return out;
  }
  std::vector<const tensor::ModelState*> models;
  models.reserve(held_.size());
  for (const tensor::ModelState& m : held_) models.push_back(&m);
  if (options_.rule == AggregationRule::kMedian) return fl::CoordinateWiseMedian(models);
  return fl::CoordinateWiseTrimmedMean(models, options_.trim_fraction);
}

}  // namespace fedec::server
