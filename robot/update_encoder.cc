#include "robot/update_encoder.h"

#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"

namespace fedec::robot {

StatusOr<std::string> EncodeUpdate(const tensor::ModelState& local,
                                   const std::optional<tensor::ModelState>& base,
                                   int64_t base_round, const UpdateCodecOptions& options,
                                   std::optional<tensor::ModelState>* residual) {
  proto::BlobEncodeOptions blob;
  const bool topk = options.codec == "topk";
  if (topk) {
    blob.codec = base ? proto::TensorCodec::kSparseFp16 : proto::TensorCodec::kFp16;
  } else {
    ASSIGN_OR_RETURN(blob.codec, proto::ParseTensorCodec(options.codec));
  }
  if (!base) return proto::EncodeBlob(local, proto::BlobKind::kFull, 0, blob);
  ASSIGN_OR_RETURN(tensor::ModelState delta, proto::ComputeDelta(local, *base));
  if (topk) {
    proto::TopKOptions topk_options;
    topk_options.density = options.topk_density;
    proto::TopKCompressor compressor(topk_options);
    if (residual->has_value()) compressor.set_residual(**residual);
    delta = compressor.Compress(delta);
    *residual = compressor.residual();
  }
  return proto::EncodeBlob(delta, proto::BlobKind::kUpdate, static_cast<uint64_t>(base_round),
                           blob);
}

}  // namespace fedec::robot
