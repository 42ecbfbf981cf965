#include "robot/update_encoder.h"

#include <algorithm>
#include <cstdlib>

#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"

namespace fedec::robot {

const std::vector<std::string>& UpdateCodecNames() {
  static const std::vector<std::string> names = {"fp32", "fp16", "int8", "topk", "topk8"};
  return names;
}

StatusOr<UpdateCodecOptions> ParseUpdateCodec(const std::string& spec, double default_density) {
  UpdateCodecOptions options{spec.substr(0, spec.find('@')), default_density};
  const auto& names = UpdateCodecNames();
  if (std::find(names.begin(), names.end(), options.codec) == names.end()) {
    return InvalidArgumentError(fmt::format(
        "update codec '{}': unknown codec (fp32, fp16, int8, topk, topk8)", spec));
  }
  if (options.codec.size() == spec.size()) return options;
  const std::string density = spec.substr(options.codec.size() + 1);
  char* end = nullptr;
  options.topk_density = std::strtod(density.c_str(), &end);
  const bool topk = options.codec == "topk" || options.codec == "topk8";
  if (!topk || density.empty() || *end != '\0' || !(options.topk_density > 0) ||
      options.topk_density > 1) {
    return InvalidArgumentError(fmt::format(
        "update codec '{}': want NAME@DENSITY with a top-k codec and 0 < DENSITY <= 1", spec));
  }
  return options;
}

StatusOr<std::string> EncodeUpdate(const tensor::ModelState& local,
                                   const std::optional<tensor::ModelState>& base,
                                   int64_t base_round, const UpdateCodecOptions& options,
                                   std::optional<tensor::ModelState>* residual) {
  proto::BlobEncodeOptions blob;
  const bool int8_values = options.codec == "topk8";
  const bool topk = options.codec == "topk" || int8_values;
  if (topk) {
    blob.codec = !base         ? proto::TensorCodec::kFp16
                 : int8_values ? proto::TensorCodec::kSparseInt8
                               : proto::TensorCodec::kSparseFp16;
  } else {
    ASSIGN_OR_RETURN(blob.codec, proto::ParseTensorCodec(options.codec));
  }
  if (!base) return proto::EncodeBlob(local, proto::BlobKind::kFull, 0, blob);
  ASSIGN_OR_RETURN(tensor::ModelState delta, proto::ComputeDelta(local, *base));
  if (topk) {
    proto::TopKOptions topk_options;
    topk_options.density = options.topk_density;
    topk_options.int8_values = int8_values;
    proto::TopKCompressor compressor(topk_options);
    if (residual->has_value()) compressor.set_residual(**residual);
    delta = compressor.Compress(delta);
    *residual = compressor.residual();
  }
  return proto::EncodeBlob(delta, proto::BlobKind::kUpdate, static_cast<uint64_t>(base_round),
                           blob);
}

}  // namespace fedec::robot
