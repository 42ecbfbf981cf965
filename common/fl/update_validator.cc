#include "common/fl/update_validator.h"

#include <cmath>

#include "common/base/check.h"
#include "fmt/format.h"

namespace fedec::fl {

UpdateValidator::UpdateValidator(std::string_view robot_id, const tensor::ModelState& layout,
                                 const UpdateLimits& limits)
    : robot_id_(robot_id), layout_(layout), limits_(limits) {}

Status UpdateValidator::Reject(std::string_view detail) {
  if (verdict_.ok()) {
    verdict_ = InvalidArgumentError(fmt::format("update from {}: {}", robot_id_, detail));
  }
  return verdict_;
}

Status UpdateValidator::AddTensor(const tensor::NamedTensor& tensor, std::span<const float> base) {
  return Add(tensor, base, /*is_delta=*/false);
}

Status UpdateValidator::AddDelta(const tensor::NamedTensor& delta, std::span<const float> base) {
  return Add(delta, base, /*is_delta=*/true);
}

std::string UpdateValidator::LayoutMismatch(const tensor::NamedTensor& tensor) const {
  const size_t index = tensors_;
  if (index >= layout_.tensors.size()) {
    return fmt::format("model has more than the {} tensors expected", layout_.tensors.size());
  }
  const tensor::NamedTensor& want = layout_.tensors[index];
  if (tensor.name != want.name) {
    return fmt::format("tensor {} is named '{}', expected '{}'", index, tensor.name, want.name);
  }
  if (tensor.shape != want.shape) {
    return fmt::format("tensor '{}' has shape {}, expected {}", want.name,
                       tensor::ShapeToString(tensor.shape), tensor::ShapeToString(want.shape));
  }
  if (tensor.numel() != tensor::ShapeElements(want.shape)) {
    return fmt::format("tensor '{}' of shape {} holds {} values", want.name,
                       tensor::ShapeToString(want.shape), tensor.numel());
  }
  return "";
}

namespace {

// The sums of squares run in kLanes interleaved partial sums, added together at the end of
// each tensor: independent chains that the compiler keeps in vector registers, where one
// running sum is a chain of dependent additions (the server validates every upload, and
// that chain was its costliest loop). The order of the additions is fixed by this code,
// not by the CPU. Squares of floats summed in double cannot overflow (at most 2^31 values
// of at most 2^256 each), so a sum that is not finite means a value that is not.
constexpr size_t kLanes = 8;

struct SumsOfSquares {
  double model = 0;  // Of the values (the model the update makes).
  double delta = 0;  // Of value - base, when there is a base.
};

// `values`, or base + values for a delta (as proto::ApplyDelta adds them).
template <bool kIsDelta, bool kHasBase>
SumsOfSquares SumSquares(std::span<const float> values, std::span<const float> base) {
  double model[kLanes] = {};
  double delta[kLanes] = {};
  auto add = [&](size_t i, size_t lane) {
    const float value = kIsDelta ? base[i] + values[i] : values[i];
    model[lane] += static_cast<double>(value) * value;
    if constexpr (kHasBase) {
      const double step = static_cast<double>(value) - base[i];
      delta[lane] += step * step;
    }
  };
  const size_t n = values.size();
  size_t at = 0;
  for (; at + kLanes <= n; at += kLanes) {
    for (size_t lane = 0; lane < kLanes; ++lane) add(at + lane, lane);
  }
  for (size_t lane = 0; at + lane < n; ++lane) add(at + lane, lane);
  SumsOfSquares sums;
  for (size_t l = 0; l < kLanes; ++l) {
    sums.model += model[l];
    sums.delta += delta[l];
  }
  return sums;
}

}  // namespace

Status UpdateValidator::Add(const tensor::NamedTensor& tensor, std::span<const float> base,
                            bool is_delta) {
  RETURN_IF_ERROR(verdict_);
  if (std::string mismatch = LayoutMismatch(tensor); !mismatch.empty()) return Reject(mismatch);
  const std::vector<float>& values = tensor.values;
  CHECK(base.size() == values.size() || (base.empty() && !is_delta))
      << "base tensor '" << tensor.name << "' has " << base.size() << " values, the update "
      << values.size();
  const SumsOfSquares sums = is_delta        ? SumSquares<true, true>(values, base)
                             : base.empty() ? SumSquares<false, false>(values, base)
                                            : SumSquares<false, true>(values, base);
  if (!std::isfinite(sums.model)) {
    for (size_t i = 0; i < values.size(); ++i) {
      const float value = is_delta ? base[i] + values[i] : values[i];
      if (!std::isfinite(value)) {
        return Reject(fmt::format("tensor '{}' value {} is {}", tensor.name, i,
                                  static_cast<double>(value)));
      }
    }
    CHECK(false) << "tensor '" << tensor.name << "': sum of squares " << sums.model
                 << " of finite values";
  }
  model_sum_sq_ += sums.model;
  delta_sum_sq_ += sums.delta;
  ++tensors_;
  return OkStatus();
}

Status UpdateValidator::CheckTensorCount(size_t count) {
  RETURN_IF_ERROR(verdict_);
  if (count == layout_.tensors.size()) return OkStatus();
  return Reject(fmt::format("model has {} tensors, expected {}", count, layout_.tensors.size()));
}

Status UpdateValidator::Finish() {
  RETURN_IF_ERROR(CheckTensorCount(tensors_));
  const double norm = std::sqrt(model_sum_sq_);
  if (limits_.max_l2_norm > 0 && norm > limits_.max_l2_norm) {
    return Reject(
        fmt::format("L2 norm {:.6g} exceeds the bound {:.6g}", norm, limits_.max_l2_norm));
  }
  const double delta_norm = std::sqrt(delta_sum_sq_);
  if (limits_.max_delta_l2_norm > 0 && delta_norm > limits_.max_delta_l2_norm) {
    return Reject(fmt::format("delta L2 norm {:.6g} exceeds the bound {:.6g}", delta_norm,
                              limits_.max_delta_l2_norm));
  }
  return OkStatus();
}

}  // namespace fedec::fl
