// Weight blob: the file and wire format of a model or a model update, versions 1 and 2.
// Every integer is little-endian. A blob is a 64-byte header and a body:
//
//   offset size field
//   0      4    magic            "FDWB"
//   4      1    version          1, or 2 when a tensor uses sparse-int8 (the one codec
//                                version 2 adds); a reader rejects versions it does not know
//                                and a codec its blob's version does not have
//   5      1    kind             0 = full model, 1 = update (deltas against a base model)
//   6      2    flags            bit 0: body is one zlib stream; other bits must be 0
//   8      8    base_round       for updates, the round of the model the deltas are against
//   16     8    raw_body_len     bytes of the body once inflated
//   24     8    stored_body_len  bytes that follow the header (== the rest of the blob)
//   32     32   body_sha256      SHA-256 of the raw body
//   64     ...  body             (zlib-compressed when flag bit 0 is set)
//
// The raw body: u32 tensor_count, then one record per tensor, in model order:
//
//   u16 name_len, name bytes     1..1024 bytes, unique within the blob
//   u8  flags                    bit 0 is_parameter, bit 1 data shuffled; others 0
//   u8  codec                    TensorCodec (tensor_codec.h)
//   u8  ndim                     0..8
//   i64 dims[ndim]               each >= 0; their product is numel
//   ... codec parameters         ParamsBytes(codec, dims[0]) bytes
//   u64 data_len                 must equal ExpectedDataBytes(codec, params, numel)
//   ... data
//
// Decoding checks, before it allocates: the header's lengths against the caller's cap and
// the actual bytes, inflation bounded to raw_body_len, the SHA-256, then every record's
// lengths against what remains and the running element count against a cap; trailing
// bytes are an error. Golden vectors live in tests/proto_bin/blob_format_test.cc.
//
// Version policy: a new codec or flag is a new version; readers reject versions they do
// not know rather than guess (blobs on disk are converted with `fedec blob convert`).
//
// Thread-safety: pure functions.
#ifndef FEDEC_PROTO_BIN_BLOB_FORMAT_H_
#define FEDEC_PROTO_BIN_BLOB_FORMAT_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/sha256.h"
#include "proto_bin/tensor_codec.h"

namespace fedec::proto {

inline constexpr char kBlobMagic[4] = {'F', 'D', 'W', 'B'};
// The newest version this code reads; it writes the oldest that holds the blob's codec.
inline constexpr uint8_t kBlobVersion = 2;
inline constexpr size_t kBlobHeaderBytes = 64;
inline constexpr uint32_t kMaxBlobTensors = 65536;

enum class BlobKind : uint8_t { kFull = 0, kUpdate = 1 };

struct BlobEncodeOptions {
  TensorCodec codec = TensorCodec::kFp32;  // For tensors of at least min_lossy_elements.
  // Smaller tensors (biases, batch-norm statistics) stay fp32: they cost little and are
  // sensitive.
  int64_t min_lossy_elements = 1024;
  bool shuffle = true;
  int zlib_level = 6;  // 0 stores the body uncompressed.
};

struct BlobDecodeOptions {
  uint64_t max_raw_body_bytes = uint64_t{1} << 31;   // 2 GiB.
  uint64_t max_total_elements = uint64_t{1} << 28;   // 256 M floats = 1 GiB decoded.
};

struct BlobTensorInfo {
  std::string name;
  std::vector<int64_t> shape;
  bool is_parameter = true;
  TensorCodec codec = TensorCodec::kFp32;
  bool shuffled = false;
  uint64_t stored_bytes = 0;  // Parameters + data, before zlib.
};

struct Blob {
  BlobKind kind = BlobKind::kFull;
  uint64_t base_round = 0;
  bool compressed = false;
  uint64_t raw_body_bytes = 0;
  uint64_t stored_body_bytes = 0;
  tensor::ModelState state;
  std::vector<BlobTensorInfo> tensors;
};

// Encodes `state` (REQUIRES: state.CheckWellFormed().ok()).
std::string EncodeBlob(const tensor::ModelState& state, BlobKind kind, uint64_t base_round,
                       const BlobEncodeOptions& options = {});

// Decodes a blob; every error is INVALID_ARGUMENT (RESOURCE_EXHAUSTED for caps) naming the
// offending field or tensor.
StatusOr<Blob> DecodeBlob(std::string_view blob, const BlobDecodeOptions& options = {});

// The pieces of DecodeBlob that BlobStreamDecoder (blob_stream.h) shares, so that both
// accept exactly the same blobs.
struct BlobHeader {
  uint8_t version = 0;
  BlobKind kind = BlobKind::kFull;
  bool compressed = false;
  uint64_t base_round = 0;
  uint64_t raw_body_bytes = 0;
  uint64_t stored_body_bytes = 0;
  std::array<uint8_t, 32> body_sha256{};
};
// Checks the 64-byte header of a blob of `blob_bytes` bytes in all (lengths, caps, magic,
// version, kind, flags).
StatusOr<BlobHeader> ParseBlobHeader(std::string_view header, uint64_t blob_bytes,
                                     const BlobDecodeOptions& options = {});
// The byte length of the tensor record `bytes` starts with, once enough of it is there to
// know and all of it is there; nullopt while bytes are missing.
std::optional<uint64_t> BlobRecordLength(std::string_view bytes);
// Decodes exactly one tensor record (the index-th), adding its elements to *elements.
Status DecodeBlobRecord(std::string_view record, uint8_t version, size_t index,
                        const BlobDecodeOptions& options, uint64_t* elements,
                        BlobTensorInfo* info, tensor::NamedTensor* tensor);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_BLOB_FORMAT_H_
