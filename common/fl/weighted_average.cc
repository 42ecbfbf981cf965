#include "common/fl/weighted_average.h"

#include <cmath>

#include "common/base/check.h"
#include "common/fl/update_validation.h"
#include "fmt/format.h"

namespace fedec::fl {

void AccumulateScaled(const float* values, int64_t n, double weight, double* sum) {
  // A plain loop that GCC vectorises to AVX-512 converts + FMAs under -O3 -march=native.
  for (int64_t i = 0; i < n; ++i) sum[i] += weight * static_cast<double>(values[i]);
}

WeightedAverager::WeightedAverager(const tensor::ModelState& reference,
                                   double clip_delta_l2_norm)
    : layout_(reference), clip_delta_l2_norm_(clip_delta_l2_norm) {
  CHECK_OK(reference.CheckWellFormed());
  CHECK(clip_delta_l2_norm >= 0);
  sums_.reserve(layout_.tensors.size());
  for (tensor::NamedTensor& t : layout_.tensors) {
    sums_.emplace_back(t.values.size(), 0.0);
    if (clip_delta_l2_norm_ == 0) {
      t.values.clear();
      t.values.shrink_to_fit();
    }
  }
}

Status WeightedAverager::Add(const tensor::ModelState& model, double weight) {
  if (!(weight > 0) || !std::isfinite(weight)) {
    return InvalidArgumentError(fmt::format("averaging weight {} must be finite and > 0",
                                            weight));
  }
  if (model.tensors.size() != layout_.tensors.size()) {
    return InvalidArgumentError(fmt::format("averaging: model has {} tensors, expected {}",
                                            model.tensors.size(), layout_.tensors.size()));
  }
  for (size_t t = 0; t < model.tensors.size(); ++t) {
    const tensor::NamedTensor& m = model.tensors[t];
    const tensor::NamedTensor& l = layout_.tensors[t];
    if (m.name != l.name || m.shape != l.shape || m.values.size() != sums_[t].size()) {
      return InvalidArgumentError(fmt::format(
          "averaging: tensor {} is '{}' {} with {} values, expected '{}' {}", t, m.name,
          tensor::ShapeToString(m.shape), m.values.size(), l.name,
          tensor::ShapeToString(l.shape)));
    }
  }
  double scale = 1.0;  // The factor applied to the delta when clipping.
  if (clip_delta_l2_norm_ > 0) {
    const double norm = DeltaL2Norm(model, layout_);
    if (norm > clip_delta_l2_norm_) {
      scale = clip_delta_l2_norm_ / norm;
      ++clipped_count_;
    }
  }
  for (size_t t = 0; t < model.tensors.size(); ++t) {
    const std::vector<float>& v = model.tensors[t].values;
    double* sum = sums_[t].data();
    if (scale == 1.0) {
      AccumulateScaled(v.data(), static_cast<int64_t>(v.size()), weight, sum);
    } else {
      // w * (ref + scale * (x - ref)) = w * scale * x + w * (1 - scale) * ref.
      const std::vector<float>& ref = layout_.tensors[t].values;
      AccumulateScaled(v.data(), static_cast<int64_t>(v.size()), weight * scale, sum);
      AccumulateScaled(ref.data(), static_cast<int64_t>(ref.size()), weight * (1 - scale),
                       sum);
    }
  }
  total_weight_ += weight;
  ++count_;
  return OkStatus();
}

StatusOr<tensor::ModelState> WeightedAverager::Result() const {
  if (count_ == 0) return FailedPreconditionError("averaging: no model was added");
  tensor::ModelState out = layout_;
  for (size_t t = 0; t < out.tensors.size(); ++t) {
    std::vector<float>& v = out.tensors[t].values;
    v.resize(sums_[t].size());
    for (size_t i = 0; i < v.size(); ++i) {
      v[i] = static_cast<float>(sums_[t][i] / total_weight_);
    }
  }
  return out;
}

}  // namespace fedec::fl
