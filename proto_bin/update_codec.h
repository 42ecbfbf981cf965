// Update codecs: what a robot sends instead of its whole model.
//
//   delta   = local - base, where base is the model the robot last received (ComputeDelta);
//             the server rebuilds local = base + delta (ApplyDelta).
//   top-k   = TopKCompressor keeps, per tensor, the k = ceil(density * numel) entries of
//             largest magnitude of (delta + residual) and zeroes the rest; what it did not
//             send (including the fp16 rounding of what it did) becomes the new residual,
//             kept on the robot and added into the next round's delta (error feedback,
//             as in Deep Gradient Compression / EF-SGD). The sparse result is encoded with
//             TensorCodec::kSparseFp16 (or kSparseFp32); with int8_values, the kept values
//             are rounded to the tensor's symmetric int8 grid instead (scale = largest kept
//             magnitude / 127, tensor_codec.h) and encoded with kSparseInt8: 5 bytes per
//             entry before zlib instead of 6, so that a denser update fits the same bytes.
//
// Tensors with fewer than min_elements entries (biases, batch-norm statistics) are sent
// whole and leave no residual.
//
// Thread-safety: ComputeDelta/ApplyDelta are pure; a TopKCompressor is not thread-safe.
#ifndef FEDEC_PROTO_BIN_UPDATE_CODEC_H_
#define FEDEC_PROTO_BIN_UPDATE_CODEC_H_

#include <cstdint>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::proto {

// local - base; INVALID_ARGUMENT when the layouts differ.
StatusOr<tensor::ModelState> ComputeDelta(const tensor::ModelState& local,
                                          const tensor::ModelState& base);
// base + delta; INVALID_ARGUMENT when the layouts differ.
StatusOr<tensor::ModelState> ApplyDelta(const tensor::ModelState& base,
                                        const tensor::ModelState& delta);

struct TopKOptions {
  double density = 0.01;         // Fraction of each tensor's entries sent, in (0, 1].
  bool fp16_values = true;       // Values as sent are rounded to fp16.
  int64_t min_elements = 1024;   // Same threshold as BlobEncodeOptions::min_lossy_elements.
  bool int8_values = false;      // Values rounded to int8 (kSparseInt8); overrides fp16.
};

class TopKCompressor {
 public:
  // REQUIRES: 0 < options.density <= 1.
  explicit TopKCompressor(const TopKOptions& options);

  // Returns the sparse update to send for `delta` and updates the residual. A residual of
  // another layout (first round, or the model changed) is discarded.
  tensor::ModelState Compress(const tensor::ModelState& delta);

  // The error-feedback state, to be saved with the robot's state (WriteBlobFile) and
  // restored after a restart.
  const tensor::ModelState& residual() const { return residual_; }
  void set_residual(tensor::ModelState residual) { residual_ = std::move(residual); }
  const TopKOptions& options() const { return options_; }

 private:
  void CompressTensor(tensor::NamedTensor& update, std::vector<float>& residual) const;

  TopKOptions options_;
  tensor::ModelState residual_;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_UPDATE_CODEC_H_
