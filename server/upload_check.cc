#include "server/upload_check.h"

#include <cmath>

#include "fmt/format.h"

namespace fedec::server {

UploadCheck::UploadCheck(std::string robot, int64_t round, uint64_t total_bytes,
                         const tensor::ModelState* layout, fl::UpdateLimits limits,
                         BaseLookup base, proto::BlobDecodeOptions caps)
    : robot_(std::move(robot)), round_(round), layout_(*layout),
      limits_(limits), lookup_(std::move(base)),
      decoder_(total_bytes,
               [this](size_t index, const proto::BlobTensorInfo&, tensor::NamedTensor t) {
                 return OnTensor(index, std::move(t));
               },
               caps) {}

Status UploadCheck::Reject(const std::string& detail) const {
  return InvalidArgumentError(fmt::format("update from {}: {}", robot_, detail));
}

void UploadCheck::Feed(int64_t offset, std::string_view bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  if (gap_ || offset > fed_) {
    gap_ = true;
    return;
  }
  const int64_t skip = fed_ - offset;
  if (skip >= static_cast<int64_t>(bytes.size())) return;
  bytes.remove_prefix(static_cast<size_t>(skip));
  fed_ += static_cast<int64_t>(bytes.size());
  if (!verdict_.ok()) return;  // Refused already; the bytes only need to be counted.
  Status s = decoder_.Feed(bytes);
  if (!s.ok()) {
    // The check's own rejections name the update already; the decoder's are about bytes.
    verdict_ = tensor_rejected_ ? s : s.WithContext(fmt::format("upload from {}", robot_));
  }
}

int64_t UploadCheck::fed_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return gap_ ? -1 : fed_;
}

Status UploadCheck::OnTensor(size_t index, tensor::NamedTensor t) {
  Status s = CheckTensor(index, std::move(t));
  tensor_rejected_ = !s.ok();
  return s;
}

Status UploadCheck::CheckTensor(size_t index, tensor::NamedTensor t) {
  if (!base_looked_up_) {
    base_looked_up_ = true;
    const proto::BlobHeader& header = *decoder_.header();
    if (header.kind == proto::BlobKind::kUpdate) {
      ASSIGN_OR_RETURN(base_, lookup_(static_cast<int64_t>(header.base_round)));
    }
  }
  if (index >= layout_.tensors.size()) {
    return Reject(fmt::format("model has more than the {} tensors expected",
                              layout_.tensors.size()));
  }
  const tensor::NamedTensor& want = layout_.tensors[index];
  if (t.name != want.name) {
    return Reject(fmt::format("tensor {} is named '{}', expected '{}'", index, t.name, want.name));
  }
  if (t.shape != want.shape) {
    return Reject(fmt::format("tensor '{}' has shape {}, expected {}", want.name,
                              tensor::ShapeToString(t.shape), tensor::ShapeToString(want.shape)));
  }
  const float* base = base_ ? base_->tensors[index].values.data() : nullptr;
  for (size_t i = 0; i < t.values.size(); ++i) {
    const float value = base ? base[i] + t.values[i] : t.values[i];  // As ApplyDelta.
    if (!std::isfinite(value)) {
      return Reject(fmt::format("tensor '{}' value {} is {}", t.name, i,
                                static_cast<double>(value)));
    }
    model_sum_sq_ += static_cast<double>(value) * value;
    if (base) {
      const double step = static_cast<double>(value) - base[i];
      delta_sum_sq_ += step * step;
    }
  }
  ++tensors_;
  return OkStatus();
}

Status UploadCheck::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  RETURN_IF_ERROR(verdict_);
  if (Status s = decoder_.Finish(); !s.ok()) {
    return s.WithContext(fmt::format("upload from {}", robot_));
  }
  if (tensors_ != layout_.tensors.size()) {
    return Reject(
        fmt::format("model has {} tensors, expected {}", tensors_, layout_.tensors.size()));
  }
  const double norm = std::sqrt(model_sum_sq_);
  if (limits_.max_l2_norm > 0 && norm > limits_.max_l2_norm) {
    return Reject(fmt::format("L2 norm {:.6g} exceeds the bound {:.6g}", norm,
                              limits_.max_l2_norm));
  }
  const double delta_norm = std::sqrt(delta_sum_sq_);
  if (limits_.max_delta_l2_norm > 0 && delta_norm > limits_.max_delta_l2_norm) {
    return Reject(fmt::format("delta L2 norm {:.6g} exceeds the bound {:.6g}", delta_norm,
                              limits_.max_delta_l2_norm));
  }
  return OkStatus();
}

}  // namespace fedec::server
