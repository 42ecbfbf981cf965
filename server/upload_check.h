// UploadCheck: the validation of one upload done while its chunks arrive, so that the
// server's work after the last chunk is a few fsyncs, not the decoding of a large model.
//
// It feeds the durable bytes of the upload, in order, to a proto::BlobStreamDecoder and
// hands each tensor, as its record completes, to an fl::UpdateValidator: the rules the
// commit-time path (Federation::LoadUpload then fl::ValidateUpdate) applies to the whole
// model, applied tensor by tensor against the preset's layout, for a delta on the base
// model (the robot's cluster model of base_round, looked up when the header arrives).
// Tensors are dropped once checked: it holds at most one record's bytes, not the model.
// Finish gives the verdict after the last byte, when the blob's SHA-256 is known.
//
// A gap in what it is fed (a chunk lost between its store write and its feed, or two
// connections of one robot interleaving) makes it unusable(); the caller then falls back
// to validating the committed blob. The verdict is only meaningful for the exact bytes the
// store committed: the caller feeds it exactly what StateStore::AppendChunk made durable.
//
// Thread-safety: thread-safe (one mutex); the base lookup is called with it held.
#ifndef FEDEC_SERVER_UPLOAD_CHECK_H_
#define FEDEC_SERVER_UPLOAD_CHECK_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "common/base/statusor.h"
#include "common/fl/update_validation.h"
#include "common/fl/update_validator.h"
#include "common/tensor/model_state.h"
#include "proto_bin/blob_stream.h"

namespace fedec::server {

class UploadCheck {
 public:
  // The base of a delta against `base_round`, or why there is none (the rejection).
  using BaseLookup =
      std::function<StatusOr<std::shared_ptr<const tensor::ModelState>>(int64_t base_round)>;

  // `layout` must outlive the check.
  UploadCheck(std::string robot, int64_t round, uint64_t total_bytes,
              const tensor::ModelState* layout, fl::UpdateLimits limits, BaseLookup base,
              proto::BlobDecodeOptions caps);

  int64_t round() const { return round_; }
  // Takes the bytes at [offset, offset + bytes.size()) of the blob, now durable; bytes it
  // already has are skipped.
  void Feed(int64_t offset, std::string_view bytes);
  // The bytes taken so far (a prefix of the blob), or -1 once unusable.
  int64_t fed_bytes() const;
  bool usable() const { return fed_bytes() >= 0; }
  // The verdict, once every byte is fed: OK, or INVALID_ARGUMENT (RESOURCE_EXHAUSTED for a
  // cap) naming the robot and what is wrong. REQUIRES: usable().
  Status Finish();

 private:
  Status OnTensor(size_t index, const tensor::NamedTensor& t);
  Status CheckTensor(size_t index, const tensor::NamedTensor& t);

  const std::string robot_;
  const int64_t round_;
  BaseLookup lookup_;

  mutable std::mutex mu_;
  proto::BlobStreamDecoder decoder_;
  bool gap_ = false;
  int64_t fed_ = 0;  // Bytes taken (the decoder stops taking them after an error).
  Status verdict_;  // The first rejection.
  bool tensor_rejected_ = false;  // The decoder's error is the check's own rejection.
  bool base_looked_up_ = false;
  std::shared_ptr<const tensor::ModelState> base_;  // Null for a full model.
  fl::UpdateValidator validator_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_UPLOAD_CHECK_H_
