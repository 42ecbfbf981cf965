#include "tests/cross_arch/golden_cases.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "proto_bin/blob_format.h"
#include "proto_bin/message_codec.h"
#include "proto_bin/update_codec.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::cross_arch {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;

// Values k * 2^-20 * scale_pow2 for k a signed 20-bit integer from an LCG: exact in
// binary32 (at most 21 significant bits), the same on every CPU.
std::vector<float> LcgValues(uint32_t seed, int64_t n, int scale_exp) {
  std::vector<float> out(static_cast<size_t>(n));
  uint32_t s = seed;
  for (auto& v : out) {
    s = s * 1664525u + 1013904223u;
    const int32_t k = static_cast<int32_t>(s >> 12) - (1 << 19);
    v = std::ldexp(static_cast<float>(k), scale_exp - 20);
  }
  return out;
}

NamedTensor Tensor(std::string name, std::vector<int64_t> shape, uint32_t seed, int scale_exp,
                   bool is_parameter = true) {
  const int64_t n = tensor::ShapeElements(shape);
  return NamedTensor{std::move(name), std::move(shape), LcgValues(seed, n, scale_exp),
                     is_parameter};
}

// A perturbation of `base`: what local training moved, at 2^-6 of the weights' scale.
ModelState Step(const ModelState& base, uint32_t seed) {
  ModelState local = base;
  for (size_t i = 0; i < local.tensors.size(); ++i) {
    std::vector<float> d = LcgValues(seed + uint32_t(i), local.tensors[i].numel(), -7);
    for (size_t j = 0; j < d.size(); ++j) local.tensors[i].values[j] += d[j];
  }
  return local;
}

float MaxAbs(const std::vector<float>& v) {
  float m = 0;
  for (float x : v) m = std::max(m, std::fabs(x));
  return m;
}

// The error a lossy codec may leave on a tensor of `values` (tensor_codec.h).
float Tolerance(proto::TensorCodec codec, const NamedTensor& t) {
  const bool lossy = t.numel() >= proto::BlobEncodeOptions{}.min_lossy_elements;
  const float max_abs = MaxAbs(t.values);
  if (!lossy || codec == proto::TensorCodec::kFp32) return 0.0f;
  if (codec == proto::TensorCodec::kFp16) return max_abs * 0x1p-11f;  // Half an fp16 ulp.
  // int8 (affine): half a step of (max - min) / 255 <= 2 max|v| / 255, plus the binary32
  // rounding of min + q * scale (a few ulps of max|v|).
  return max_abs / 255.0f + max_abs * 0x1p-20f;
}

GoldenCase FullModelCase(const std::string& name, proto::TensorCodec codec) {
  GoldenCase c{name, CaseKind::kBlob};
  c.reference = BaseModel();
  proto::BlobEncodeOptions options;
  options.codec = codec;
  c.bytes = proto::EncodeBlob(c.reference, proto::BlobKind::kFull, 0, options);
  for (const auto& t : c.reference.tensors) c.tolerance.push_back(Tolerance(codec, t));
  return c;
}

// Two rounds of top-k with error feedback: the round-2 update as sent, and the residual the
// robot keeps after it (saved with its state, blob fp32).
std::vector<GoldenCase> TopKCases(const std::string& name, bool int8_values) {
  proto::TopKOptions options;
  options.density = 0.05;
  options.int8_values = int8_values;
  proto::TopKCompressor topk(options);
  const ModelState base = BaseModel();
  const ModelState round1 = Step(base, 101), round2 = Step(round1, 202);
  topk.Compress(*proto::ComputeDelta(round1, base));
  GoldenCase update{name, CaseKind::kBlob};
  update.reference = topk.Compress(*proto::ComputeDelta(round2, round1));
  proto::BlobEncodeOptions blob;
  blob.codec = int8_values ? proto::TensorCodec::kSparseInt8 : proto::TensorCodec::kSparseFp16;
  update.bytes = proto::EncodeBlob(update.reference, proto::BlobKind::kUpdate, 7, blob);
  // The compressor rounds what it keeps exactly as the decoder rebuilds it
  // (update_codec.h), so the decoded update is the sent one: no tolerance.
  update.tolerance.assign(update.reference.tensors.size(), 0.0f);
  GoldenCase residual{name + "_residual", CaseKind::kBlob};
  residual.reference = topk.residual();
  blob.codec = proto::TensorCodec::kFp32;
  residual.bytes = proto::EncodeBlob(residual.reference, proto::BlobKind::kFull, 0, blob);
  residual.tolerance.assign(residual.reference.tensors.size(), 0.0f);
  return {update, residual};
}

GoldenCase FramesCase(const std::string& model_blob) {
  GoldenCase c{"session_frames", CaseKind::kFrames};
  std::vector<float> embedding = LcgValues(7, 64, -1);
  proto::UploadBegin begin{3, "robot-a1", 812, embedding, proto::Sha256Of(model_blob),
                           model_blob.size(), 4096};
  c.messages = {begin,
                proto::UploadChunk{3, 0, model_blob.substr(0, 4096)},
                proto::ChunkAck{3, 4096},
                proto::ModelMsg{4, 1, model_blob},
                proto::Join{950, embedding},
                proto::Heartbeat{0x0102030405060708}};
  proto::MessageWriter writer;
  writer.StartEncryption(proto::testing::TestKey());
  for (const auto& m : c.messages) c.bytes += writer.Encode(m);
  return c;
}

}  // namespace

const char* ArchName() {
#if defined(__x86_64__)
  return "x86_64";
#elif defined(__aarch64__)
  return "aarch64";
#else
  return "other";
#endif
}

ModelState BaseModel() {
  ModelState m;
  m.tensors.push_back(Tensor("enc.0.weight", {32, 4, 3, 3}, 1, -2));    // 1152: lossy.
  m.tensors.push_back(Tensor("enc.0.bias", {32}, 2, -4));               // Stays fp32.
  m.tensors.push_back(Tensor("enc.1.running_mean", {32}, 3, -3, false));
  m.tensors.push_back(Tensor("dec.0.weight", {16, 32, 3, 3}, 4, -3));   // 4608: lossy.
  m.tensors.push_back(Tensor("head.weight", {8, 160}, 5, 0));           // 1280: lossy.
  return m;
}

std::vector<GoldenCase> MakeGoldenCases() {
  std::vector<GoldenCase> cases = {FullModelCase("full_fp32", proto::TensorCodec::kFp32),
                                   FullModelCase("full_fp16", proto::TensorCodec::kFp16),
                                   FullModelCase("full_int8", proto::TensorCodec::kInt8),
                                   FullModelCase("full_int8_channel",
                                                 proto::TensorCodec::kInt8PerChannel)};
  for (auto& c : TopKCases("update_topk_fp16", false)) cases.push_back(std::move(c));
  for (auto& c : TopKCases("update_topk_int8", true)) cases.push_back(std::move(c));
  cases.push_back(FramesCase(cases[2].bytes));
  return cases;
}

std::string ValuesAsBytes(const ModelState& state) {
  static_assert(std::endian::native == std::endian::little);
  std::string out;
  for (const auto& t : state.tensors) {
    const size_t at = out.size();
    out.resize(at + t.values.size() * 4);
    if (!t.values.empty()) std::memcpy(out.data() + at, t.values.data(), t.values.size() * 4);
  }
  return out;
}

}  // namespace fedec::cross_arch
