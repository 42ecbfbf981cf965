#include "proto_bin/blob_format.h"

#include <cstring>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"
#include "proto_bin/zlib_codec.h"

namespace fedec::proto {
namespace {

constexpr size_t kMaxTensorNameBytes = 1024;
constexpr uint8_t kMaxDims = 8;
constexpr uint8_t kTensorIsParameter = 1;
constexpr uint8_t kTensorShuffled = 2;
constexpr uint16_t kBlobCompressed = 1;

int64_t Dim0(const std::vector<int64_t>& shape) { return shape.empty() ? 1 : shape[0]; }

void EncodeRecord(const tensor::NamedTensor& t, const BlobEncodeOptions& options,
                  ByteWriter& w) {
  const bool lossy = t.numel() >= options.min_lossy_elements;
  const TensorCodec codec = lossy ? options.codec : TensorCodec::kFp32;
  const bool shuffled = options.shuffle && codec != TensorCodec::kInt8 &&
                        codec != TensorCodec::kInt8PerChannel;
  EncodedTensor e = EncodeTensor(codec, t.values, Dim0(t.shape), shuffled);
  w.String16(t.name);
  w.U8((t.is_parameter ? kTensorIsParameter : 0) | (shuffled ? kTensorShuffled : 0));
  w.U8(static_cast<uint8_t>(codec));
  w.U8(static_cast<uint8_t>(t.shape.size()));
  for (int64_t d : t.shape) w.I64(d);
  w.Bytes(e.params);
  w.U64(e.data.size());
  w.Bytes(e.data);
}

// The codecs a blob of `version` may hold: version 2 added sparse-int8.
bool CodecInVersion(uint8_t codec, uint8_t version) {
  return IsKnownTensorCodec(codec) &&
         (version >= 2 || codec != static_cast<uint8_t>(TensorCodec::kSparseInt8));
}

// The version a blob encoded with `options` must carry: the oldest that has its codec.
uint8_t VersionFor(const BlobEncodeOptions& options) {
  return options.codec == TensorCodec::kSparseInt8 ? 2 : 1;
}

// Reads one tensor record; `elements` is the running total checked against the cap.
Status DecodeRecord(ByteReader& r, uint8_t version, size_t index,
                    const BlobDecodeOptions& options, uint64_t* elements, BlobTensorInfo* out,
                    tensor::NamedTensor* tensor) {
  BlobTensorInfo info;
  info.name = r.String16(kMaxTensorNameBytes);
  const uint8_t flags = r.U8();
  const uint8_t codec = r.U8();
  const uint8_t ndim = r.U8();
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError(fmt::format("blob tensor {} '{}': {}", index, info.name, why));
  };
  if (!r.ok()) return bad("record header is truncated");
  if (info.name.empty()) return bad("empty name");
  if ((flags & ~(kTensorIsParameter | kTensorShuffled)) != 0) {
    return bad(fmt::format("reserved flag bits 0x{:02x}", flags));
  }
  if (!CodecInVersion(codec, version)) {
    return bad(fmt::format("unknown codec {} in a version-{} blob", codec, version));
  }
  if (ndim > kMaxDims) return bad(fmt::format("{} dimensions (at most {})", ndim, kMaxDims));
  for (uint8_t i = 0; i < ndim; ++i) info.shape.push_back(r.I64());
  if (!r.ok()) return bad("dimensions are truncated");
  const int64_t numel = tensor::ShapeElements(info.shape);
  if (numel < 0) return bad(fmt::format("shape {} is invalid", tensor::ShapeToString(info.shape)));
  *elements += static_cast<uint64_t>(numel);
  if (static_cast<uint64_t>(numel) > options.max_total_elements ||
      *elements > options.max_total_elements) {
    return ResourceExhaustedError(fmt::format(
        "blob tensor {} '{}': {} elements in total exceed the cap of {}", index, info.name,
        *elements, options.max_total_elements));
  }
  info.codec = static_cast<TensorCodec>(codec);
  info.shuffled = (flags & kTensorShuffled) != 0;
  info.is_parameter = (flags & kTensorIsParameter) != 0;
  const int64_t dim0 = Dim0(info.shape);
  const uint64_t params_len = ParamsBytes(info.codec, dim0);
  if (params_len > r.remaining()) return bad("codec parameters are truncated");
  std::string_view params = r.Bytes(params_len);
  StatusOr<uint64_t> expected = ExpectedDataBytes(info.codec, params, uint64_t(numel));
  if (!expected.ok()) return bad(std::string(expected.status().message()));
  const uint64_t data_len = r.U64();
  if (!r.ok() || data_len != *expected || data_len > r.remaining()) {
    return bad(fmt::format("data_len {} (expected {}, {} bytes remain)", data_len, *expected,
                           r.remaining()));
  }
  std::string_view data = r.Bytes(data_len);
  ASSIGN_OR_RETURN(std::vector<float> values,
                   DecodeTensor(info.codec, params, data, uint64_t(numel), dim0, info.shuffled));
  info.stored_bytes = params_len + data_len;
  *tensor = tensor::NamedTensor{info.name, info.shape, std::move(values), info.is_parameter};
  *out = std::move(info);
  return OkStatus();
}

Status DecodeBody(std::string_view body, uint8_t version, const BlobDecodeOptions& options,
                  Blob* blob) {
  ByteReader r(body);
  const uint32_t count = r.U32();
  if (!r.ok()) return InvalidArgumentError("blob body: no tensor count");
  if (count > kMaxBlobTensors) {
    return InvalidArgumentError(fmt::format("blob body: {} tensors (at most {})", count, kMaxBlobTensors));
  }
  uint64_t elements = 0;
  for (uint32_t i = 0; i < count; ++i) {
    BlobTensorInfo info;
    tensor::NamedTensor t;
    RETURN_IF_ERROR(DecodeRecord(r, version, i, options, &elements, &info, &t));
    blob->state.tensors.push_back(std::move(t));
    blob->tensors.push_back(std::move(info));
  }
  if (!r.AtCleanEnd()) {
    return InvalidArgumentError(fmt::format("blob body: {} trailing bytes", r.remaining()));
  }
  Status s = blob->state.CheckWellFormed();
  if (!s.ok()) return InvalidArgumentError(fmt::format("blob body: {}", s.message()));
  return OkStatus();
}

}  // namespace


StatusOr<BlobHeader> ParseBlobHeader(std::string_view header, uint64_t blob_bytes,
                                     const BlobDecodeOptions& options) {
  if (header.size() < kBlobHeaderBytes || blob_bytes < kBlobHeaderBytes) {
    return InvalidArgumentError(fmt::format("blob of {} bytes is shorter than its {}-byte header",
                                            blob_bytes, kBlobHeaderBytes));
  }
  if (std::memcmp(header.data(), kBlobMagic, 4) != 0) {
    return InvalidArgumentError("blob: bad magic (want \"FDWB\")");
  }
  ByteReader r(header.substr(4, kBlobHeaderBytes - 4));
  BlobHeader h;
  h.version = r.U8();
  const uint8_t kind = r.U8();
  const uint16_t flags = r.U16();
  h.base_round = r.U64();
  h.raw_body_bytes = r.U64();
  h.stored_body_bytes = r.U64();
  std::string_view digest = r.Bytes(32);
  std::memcpy(h.body_sha256.data(), digest.data(), 32);
  if (h.version < 1 || h.version > kBlobVersion) {
    return InvalidArgumentError(fmt::format(
        "blob: version {} is not supported (reader speaks 1 to {})", h.version, kBlobVersion));
  }
  if (kind > 1) return InvalidArgumentError(fmt::format("blob: unknown kind {}", kind));
  if ((flags & ~kBlobCompressed) != 0) {
    return InvalidArgumentError(fmt::format("blob: reserved flag bits 0x{:04x}", flags));
  }
  h.kind = static_cast<BlobKind>(kind);
  h.compressed = (flags & kBlobCompressed) != 0;
  if (h.stored_body_bytes != blob_bytes - kBlobHeaderBytes) {
    return InvalidArgumentError(fmt::format("blob: header says {} body bytes, {} follow",
                                            h.stored_body_bytes, blob_bytes - kBlobHeaderBytes));
  }
  if (h.raw_body_bytes > options.max_raw_body_bytes) {
    return ResourceExhaustedError(fmt::format("blob: raw body of {} bytes exceeds the cap of {}",
                                              h.raw_body_bytes, options.max_raw_body_bytes));
  }
  if (!h.compressed && h.raw_body_bytes != h.stored_body_bytes) {
    return InvalidArgumentError("blob: uncompressed body length differs from raw_body_len");
  }
  return h;
}

std::optional<uint64_t> BlobRecordLength(std::string_view bytes) {
  ByteReader r(bytes);
  const uint16_t name_len = r.U16();
  r.Bytes(name_len);
  r.U8();  // flags
  const uint8_t codec = r.U8();
  const uint8_t ndim = r.U8();
  if (!r.ok()) return std::nullopt;
  if (ndim > kMaxDims) return bytes.size();  // Bad: DecodeBlobRecord says why.
  std::vector<int64_t> shape;
  for (uint8_t i = 0; i < ndim; ++i) shape.push_back(r.I64());
  if (!r.ok()) return std::nullopt;
  const uint64_t params_len =
      IsKnownTensorCodec(codec) ? ParamsBytes(static_cast<TensorCodec>(codec), Dim0(shape)) : 0;
  if (params_len > r.remaining()) return std::nullopt;
  r.Bytes(params_len);
  const uint64_t data_len = r.U64();
  if (!r.ok() || data_len > r.remaining()) return std::nullopt;
  return bytes.size() - r.remaining() + data_len;
}

Status DecodeBlobRecord(std::string_view record, uint8_t version, size_t index,
                        const BlobDecodeOptions& options, uint64_t* elements,
                        BlobTensorInfo* info, tensor::NamedTensor* tensor) {
  ByteReader r(record);
  RETURN_IF_ERROR(DecodeRecord(r, version, index, options, elements, info, tensor));
  if (!r.AtCleanEnd()) {
    return InvalidArgumentError(fmt::format("blob tensor {}: {} bytes past its record", index,
                                            r.remaining()));
  }
  return OkStatus();
}

std::string EncodeBlob(const tensor::ModelState& state, BlobKind kind, uint64_t base_round,
                       const BlobEncodeOptions& options) {
  CHECK_OK(state.CheckWellFormed());
  std::string body;
  ByteWriter w(&body);
  w.U32(static_cast<uint32_t>(state.tensors.size()));
  for (const auto& t : state.tensors) EncodeRecord(t, options, w);
  const std::array<uint8_t, 32> digest = Sha256Of(body);
  std::string stored = options.zlib_level > 0 ? Deflate(body, options.zlib_level) : std::string();
  const bool compressed = options.zlib_level > 0;
  std::string out(kBlobMagic, 4);
  ByteWriter h(&out);
  h.U8(VersionFor(options));
  h.U8(static_cast<uint8_t>(kind));
  h.U16(compressed ? kBlobCompressed : 0);
  h.U64(base_round);
  h.U64(body.size());
  h.U64(compressed ? stored.size() : body.size());
  h.Bytes(std::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
  out += compressed ? stored : body;
  return out;
}

StatusOr<Blob> DecodeBlob(std::string_view bytes, const BlobDecodeOptions& options) {
  ASSIGN_OR_RETURN(BlobHeader header, ParseBlobHeader(bytes.substr(0, kBlobHeaderBytes),
                                                    bytes.size(), options));
  Blob blob;
  blob.kind = header.kind;
  blob.base_round = header.base_round;
  blob.compressed = header.compressed;
  blob.raw_body_bytes = header.raw_body_bytes;
  blob.stored_body_bytes = header.stored_body_bytes;
  std::string_view stored = bytes.substr(kBlobHeaderBytes);
  std::string inflated;
  std::string_view body = stored;
  if (blob.compressed) {
    StatusOr<std::string> out = InflateExact(stored, blob.raw_body_bytes);
    if (!out.ok()) return out.status().WithContext("blob body");
    inflated = std::move(out).value();
    body = inflated;
  }
  const std::array<uint8_t, 32> actual = Sha256Of(body);
  if (actual != header.body_sha256) {
    return InvalidArgumentError("blob: body SHA-256 does not match the header (corrupt blob)");
  }
  RETURN_IF_ERROR(DecodeBody(body, header.version, options, &blob));
  return blob;
}

}  // namespace fedec::proto
