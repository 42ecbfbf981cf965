// EncodeUpdate: the weight blob a robot uploads for its trained model, by codec:
//   fp32, fp16, int8  the delta against the base model (the last cluster model received),
//                     tensors in that codec; without a base, the whole model in it.
//   topk              the delta plus the error-feedback residual, top-k sparsified
//                     (proto::TopKCompressor), values fp16; the residual is updated in
//                     place. Without a base, the whole model in fp16.
// Small tensors (biases, batch-norm statistics) stay fp32 in every codec (the blob
// format's min_lossy_elements).
//
// Thread-safety: a pure function but for *residual.
#ifndef FEDEC_ROBOT_UPDATE_ENCODER_H_
#define FEDEC_ROBOT_UPDATE_ENCODER_H_

#include <optional>
#include <string>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::robot {

struct UpdateCodecOptions {
  std::string codec = "int8";  // fp32 | fp16 | int8 | topk
  double topk_density = 0.01;
};

// `base` and `base_round` describe the model the deltas are taken against (nullopt: send
// the whole model). `residual` is the top-k error feedback, read and updated for topk.
StatusOr<std::string> EncodeUpdate(const tensor::ModelState& local,
                                   const std::optional<tensor::ModelState>& base,
                                   int64_t base_round, const UpdateCodecOptions& options,
                                   std::optional<tensor::ModelState>* residual);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_UPDATE_ENCODER_H_
