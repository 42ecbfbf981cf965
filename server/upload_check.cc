#include "server/upload_check.h"

#include <span>

#include "common/base/check.h"
#include "fmt/format.h"

namespace fedec::server {

UploadCheck::UploadCheck(std::string robot, int64_t round, uint64_t total_bytes,
                         const tensor::ModelState* layout, fl::UpdateLimits limits,
                         BaseLookup base, proto::BlobDecodeOptions caps)
    : robot_(std::move(robot)),
      round_(round),
      lookup_(std::move(base)),
      decoder_(total_bytes,
               [this](size_t index, const proto::BlobTensorInfo&, tensor::NamedTensor t) {
                 return OnTensor(index, t);
               },
               caps),
      validator_(robot_, *layout, limits) {}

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

Status UploadCheck::OnTensor(size_t index, const tensor::NamedTensor& t) {
  Status s = CheckTensor(index, t);
  tensor_rejected_ = !s.ok();
  return s;
}

Status UploadCheck::CheckTensor(size_t index, const tensor::NamedTensor& t) {
  if (!base_looked_up_) {
    base_looked_up_ = true;
    const proto::BlobHeader& header = *decoder_.header();
    if (header.kind == proto::BlobKind::kUpdate) {
      ASSIGN_OR_RETURN(base_, lookup_(static_cast<int64_t>(header.base_round)));
    }
  }
  CHECK_EQ(index, validator_.tensors_checked());  // The decoder stops at a rejection.
  if (!base_) return validator_.AddTensor(t, {});
  // A tensor past the base's (and the layout's) last is the validator's to refuse.
  std::span<const float> base;
  if (index < base_->tensors.size()) base = base_->tensors[index].values;
  return validator_.AddDelta(t, base);
}

Status UploadCheck::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  RETURN_IF_ERROR(verdict_);
  if (Status s = decoder_.Finish(); !s.ok()) {
    return s.WithContext(fmt::format("upload from {}", robot_));
  }
  return validator_.Finish();
}

}  // namespace fedec::server
