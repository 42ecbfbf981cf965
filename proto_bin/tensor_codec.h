// TensorCodec: how one tensor's values are stored inside a weight blob (the per-tensor
// record of blob_format.h). Byte layouts, all little-endian:
//
//   kFp32            numel x f32
//   kFp16            numel x binary16 (half_float.h)
//   kInt8            params: f32 min, f32 scale; data: numel x u8 q, value = min + q*scale
//                    (affine, asymmetric; scale = (max - min) / 255, 0 for a constant tensor)
//   kInt8PerChannel  params: dims[0] x (f32 min, f32 scale), one pair per slice of axis 0;
//                    data as kInt8, each slice with its own pair
//   kSparseFp32      params: u64 count (nonzero entries); data: count x u32 gap, then
//   kSparseFp16        count x value (f32 or binary16). gap_i = index_i - index_{i-1} - 1 with
//                    index_{-1} = -1, indices strictly increasing and < numel; entries not
//                    listed are 0. REQUIRES numel < 2^32.
//   kSparseInt8      params: u64 count, f32 scale; data: count x u32 gap (as above), then
//                    count x i8 q, value = q * scale. The encoder takes scale = max|v| / 127
//                    (SparseInt8Scale) and q = round(v / scale) clamped to [-127, 127]
//                    (QuantizeSymmetricInt8); entries that round to q = 0 are not listed.
//                    A blob holding this codec is blob version 2 (blob_format.h).
//
// With `shuffled`, each run of fixed-width elements (f32, binary16, u32 gaps; u8 and i8
// are left as is) is byte-shuffled (byte_shuffle.h) before the whole blob is deflated.
//
// Thread-safety: pure functions.
#ifndef FEDEC_PROTO_BIN_TENSOR_CODEC_H_
#define FEDEC_PROTO_BIN_TENSOR_CODEC_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::proto {

enum class TensorCodec : uint8_t {
  kFp32 = 0,
  kFp16 = 1,
  kInt8 = 2,
  kInt8PerChannel = 3,
  kSparseFp32 = 4,
  kSparseFp16 = 5,
  kSparseInt8 = 6,
};

// "fp32", "fp16", "int8", "int8-channel", "sparse-fp32", "sparse-fp16", "sparse-int8".
std::string TensorCodecName(TensorCodec codec);
StatusOr<TensorCodec> ParseTensorCodec(std::string_view name);
bool IsKnownTensorCodec(uint8_t value);

// kSparseInt8's scale for `values` (max |v| / 127; 0 for all-zero or non-finite), and one
// value's code at that scale (REQUIRES scale > 0). TopKCompressor rounds with the same two
// functions, so that what it keeps as sent is what the decoder rebuilds.
float SparseInt8Scale(const std::vector<float>& values);
int QuantizeSymmetricInt8(float value, float scale);

struct EncodedTensor {
  std::string params;  // Codec parameters (see above).
  std::string data;    // Stored data, shuffled when asked.
};

// Encodes `values` of a tensor whose first dimension is `dim0` (1 for a scalar).
// REQUIRES: for sparse codecs values.size() < 2^32; for kInt8PerChannel dim0 > 0 divides
// values.size().
EncodedTensor EncodeTensor(TensorCodec codec, const std::vector<float>& values, int64_t dim0,
                           bool shuffled);

// The byte length `data` must have for these parameters, or an error when the parameters
// themselves are bad (a non-finite scale, count > numel). `params` must hold exactly the
// codec's parameters.
StatusOr<uint64_t> ExpectedDataBytes(TensorCodec codec, std::string_view params, uint64_t numel);
// The byte length of the codec's parameters (kSparseFp32/16: 8; kSparseInt8: 12;
// kInt8PerChannel: 8 * dim0).
uint64_t ParamsBytes(TensorCodec codec, int64_t dim0);

// Decodes into numel values. REQUIRES: data.size() == *ExpectedDataBytes(...).
StatusOr<std::vector<float>> DecodeTensor(TensorCodec codec, std::string_view params,
                                          std::string_view data, uint64_t numel, int64_t dim0,
                                          bool shuffled);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_TENSOR_CODEC_H_
