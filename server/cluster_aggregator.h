// ClusterAggregator: how the models of one cluster become its model, by the rule the
// server's `aggregation` key selects (RELIABILITY.md D6):
//   - kMean: the sample-weighted mean (fl::WeightedAverager), streamed: one double
//     accumulator per coordinate (2x the fp32 model size) whatever the cluster's size;
//   - kMedian: the coordinate-wise median (fl::CoordinateWiseMedian), unweighted;
//   - kTrimmedMean: per coordinate, the floor(trim_fraction * R) lowest and highest of
//     the R values dropped and the rest averaged (fl::CoordinateWiseTrimmedMean),
//     unweighted. With R < 1 / trim_fraction nothing is trimmed: a plain mean.
// The robust rules ignore sample counts: a count is itself a value an attacker chooses.
// Optional clipping (clip_delta_l2_norm > 0) applies before every rule: each model's step
// from the cluster's reference (the base of its first model) is scaled down to that norm.
//
// Memory: the robust rules need every model of the cluster at once, so they hold R fp32
// models plus the output, (R + 1) x model size (9 robots of 3.2 MB wayfast-lite = 32 MB;
// 9 of 52 MB wayfast = 520 MB); the mean holds 2x the model size whatever R is. The
// server logs the bound for a cluster of expected_robots at startup.
//
// Parallel mean (AccumulateMeans): the models of a window of uploads, of any clusters,
// are added by several threads at once, split over clusters and over fixed slices of
// each tensor (kSliceElements coordinates, whatever the thread count). Each coordinate
// of a cluster's sum is accumulated by one thread, in the window's order of models, so
// the result does not depend on the thread count or on scheduling: the same bits for
// any count, on a given build and CPU.
//
// Thread-safety: not thread-safe, except AccumulateMeans' internal threads, each of
// which writes slices no other writes.
#ifndef FEDEC_SERVER_CLUSTER_AGGREGATOR_H_
#define FEDEC_SERVER_CLUSTER_AGGREGATOR_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "common/fl/weighted_average.h"
#include "common/tensor/model_state.h"

namespace fedec::server {

enum class AggregationRule { kMean, kMedian, kTrimmedMean };

struct AggregationOptions {
  AggregationRule rule = AggregationRule::kMean;
  double trim_fraction = 0.1;     // kTrimmedMean only; in [0, 0.5).
  double clip_delta_l2_norm = 0;  // 0 = no clipping.
};

// "mean", "median", "trimmed_mean" (the config key's values); INVALID_ARGUMENT otherwise.
StatusOr<AggregationRule> ParseAggregationRule(std::string_view name);
std::string_view AggregationRuleName(AggregationRule rule);

// Bytes a cluster of `models` models of `model_bytes` each holds while it is aggregated.
int64_t AggregationMemoryBytes(AggregationRule rule, int64_t models, int64_t model_bytes);

// Coordinates per work item of the parallel mean (a multiple of 64: whole cache lines
// and vectors; fixed, so that the split does not depend on the thread count).
inline constexpr int64_t kSliceElements = 64 * 1024;

class ClusterAggregator;

// One model of a window for the parallel mean.
struct MeanInput {
  ClusterAggregator* aggregator = nullptr;
  const tensor::ModelState* model = nullptr;
  double weight = 0;
};

// Adds every input to its aggregator's mean (kMean aggregators only), on `threads`
// threads, in the order given for each aggregator. INVALID_ARGUMENT (and nothing added
// for that input) for a bad layout or weight; the statuses are per input.
std::vector<Status> AccumulateMeans(const std::vector<MeanInput>& inputs, int threads);

// Runs work(i) for i in [0, n) on `threads` threads (the caller's among them).
void ParallelFor(int threads, size_t n, const std::function<void(size_t)>& work);

class ClusterAggregator {
 public:
  // `reference` fixes the layout and is the clipping origin.
  // REQUIRES: reference.CheckWellFormed() is OK; options.trim_fraction in [0, 0.5).
  ClusterAggregator(const tensor::ModelState& reference, const AggregationOptions& options);

  // Adds one validated model with weight `weight` (> 0; the robust rules ignore it).
  // INVALID_ARGUMENT, and nothing added, for a layout that differs or a bad weight.
  Status Add(tensor::ModelState model, double weight);
  bool is_mean() const { return options_.rule == AggregationRule::kMean; }
  // The cluster's model; FAILED_PRECONDITION if nothing was added.
  StatusOr<tensor::ModelState> Result() const;

  int64_t count() const { return count_; }
  int64_t clipped_count() const { return clipped_count_; }

 private:
  friend std::vector<Status> AccumulateMeans(const std::vector<MeanInput>& inputs, int threads);
  // kMean: checks `model` and returns the factor its step from the reference is scaled
  // by (1 without clipping), counting it; the sums are added separately.
  StatusOr<double> PrepareMean(const tensor::ModelState& model, double weight);
  // kMean: sum += weight * (scale * x + (1 - scale) * ref) over coordinates [begin, end)
  // of tensor `t`.
  void AccumulateSlice(size_t t, int64_t begin, int64_t end, const tensor::ModelState& model,
                       double weight, double scale);

  AggregationOptions options_;
  tensor::ModelState reference_;          // Values kept only when clipping.
  std::vector<std::vector<double>> sums_;  // kMean: one per tensor.
  double total_weight_ = 0;               // kMean.
  std::vector<tensor::ModelState> held_;  // The robust rules.
  int64_t count_ = 0;
  int64_t clipped_count_ = 0;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CLUSTER_AGGREGATOR_H_
