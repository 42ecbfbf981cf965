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

Status UpdateValidator::Add(const tensor::NamedTensor& tensor, std::span<const float> base,
                            bool is_delta) {
  RETURN_IF_ERROR(verdict_);
  if (std::string mismatch = LayoutMismatch(tensor); !mismatch.empty()) return Reject(mismatch);
  const std::vector<float>& values = tensor.values;
  CHECK(base.size() == values.size() || (base.empty() && !is_delta))
      << "base tensor '" << tensor.name << "' has " << base.size() << " values, the update "
      << values.size();
  for (size_t i = 0; i < values.size(); ++i) {
    const float value = is_delta ? base[i] + values[i] : values[i];  // As proto::ApplyDelta.
    if (!std::isfinite(value)) {
      return Reject(
          fmt::format("tensor '{}' value {} is {}", tensor.name, i, static_cast<double>(value)));
    }
    model_sum_sq_ += static_cast<double>(value) * value;
    if (!base.empty()) {
      const double step = static_cast<double>(value) - base[i];
      delta_sum_sq_ += step * step;
    }
  }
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
