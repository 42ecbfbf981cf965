// EncodeUpdate: the weight blob a robot uploads for its trained model, by codec:
//   fp32, fp16, int8  the delta against the base model (the last cluster model received),
//                     tensors in that codec; without a base, the whole model in it.
//   topk              the delta plus the error-feedback residual, top-k sparsified
//                     (proto::TopKCompressor), values fp16; the residual is updated in
//                     place. Without a base, the whole model in fp16.
//   topk8             as topk, the values rounded to int8 with one scale per tensor
//                     (proto::TensorCodec::kSparseInt8, blob version 2).
// Small tensors (biases, batch-norm statistics) stay fp32 in every codec (the blob
// format's min_lossy_elements).
//
// Thread-safety: a pure function but for *residual.
#ifndef FEDEC_ROBOT_UPDATE_ENCODER_H_
#define FEDEC_ROBOT_UPDATE_ENCODER_H_

#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::robot {

struct UpdateCodecOptions {
  std::string codec = "int8";  // fp32 | fp16 | int8 | topk | topk8
  double topk_density = 0.01;
};

// The codec names EncodeUpdate knows.
const std::vector<std::string>& UpdateCodecNames();

// "NAME" or "NAME@DENSITY" (a top-k codec at that density, e.g. "topk8@0.1") as options;
// `default_density` when none is given. INVALID_ARGUMENT names the bad spec.
StatusOr<UpdateCodecOptions> ParseUpdateCodec(const std::string& spec, double default_density);

// `base` and `base_round` describe the model the deltas are taken against (nullopt: send
// the whole model). `residual` is the top-k error feedback, read and updated for topk.
StatusOr<std::string> EncodeUpdate(const tensor::ModelState& local,
                                   const std::optional<tensor::ModelState>& base,
                                   int64_t base_round, const UpdateCodecOptions& options,
                                   std::optional<tensor::ModelState>* residual);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_UPDATE_ENCODER_H_
