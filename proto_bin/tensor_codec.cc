#include "proto_bin/tensor_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <bit>
#include <limits>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"
#include "proto_bin/byte_shuffle.h"
#include "proto_bin/half_float.h"

namespace fedec::proto {
namespace {

struct Affine {
  float min = 0;
  float scale = 0;
};

Affine FitAffine(const float* v, size_t n) {
  if (n == 0) return {};
  auto [lo, hi] = std::minmax_element(v, v + n);
  Affine a{*lo, (*hi - *lo) / 255.0f};
  if (!std::isfinite(a.scale)) a.scale = 0;
  return a;
}

void Quantize(const float* v, size_t n, Affine a, std::string* out) {
  for (size_t i = 0; i < n; ++i) {
    float q = a.scale > 0 ? std::nearbyint((v[i] - a.min) / a.scale) : 0.0f;
    q = std::clamp(q, 0.0f, 255.0f);
    out->push_back(static_cast<char>(static_cast<uint8_t>(q)));
  }
}

std::string MaybeShuffle(std::string data, size_t width, bool shuffled) {
  return shuffled ? ShuffleBytes(data, width) : data;
}

std::string MaybeUnshuffle(std::string_view data, size_t width, bool shuffled) {
  return shuffled ? UnshuffleBytes(data, width) : std::string(data);
}

bool IsSparse(TensorCodec c) {
  return c == TensorCodec::kSparseFp32 || c == TensorCodec::kSparseFp16 ||
         c == TensorCodec::kSparseInt8;
}

// Bytes of one sparse value as stored.
size_t SparseValueWidth(TensorCodec c) {
  return c == TensorCodec::kSparseFp32 ? 4 : c == TensorCodec::kSparseFp16 ? 2 : 1;
}

void EncodeSparse(TensorCodec codec, const std::vector<float>& values, bool shuffled,
                  EncodedTensor* out) {
  CHECK_LT(values.size(), uint64_t{1} << 32);
  const float scale = codec == TensorCodec::kSparseInt8 ? SparseInt8Scale(values) : 0.0f;
  std::string gaps, vals;
  ByteWriter g(&gaps), v(&vals);
  int64_t previous = -1;
  uint64_t count = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    const int q = scale > 0 ? QuantizeSymmetricInt8(values[i], scale) : 0;
    if (values[i] == 0.0f || (codec == TensorCodec::kSparseInt8 && q == 0)) continue;
    g.U32(static_cast<uint32_t>(static_cast<int64_t>(i) - previous - 1));
    if (codec == TensorCodec::kSparseFp32) {
      v.F32(values[i]);
    } else if (codec == TensorCodec::kSparseFp16) {
      v.U16(FloatToHalf(values[i]));
    } else {
      v.U8(static_cast<uint8_t>(static_cast<int8_t>(q)));
    }
    previous = static_cast<int64_t>(i);
    ++count;
  }
  ByteWriter params(&out->params);
  params.U64(count);
  if (codec == TensorCodec::kSparseInt8) params.F32(scale);
  out->data = MaybeShuffle(std::move(gaps), 4, shuffled);
  const size_t width = SparseValueWidth(codec);
  out->data += width == 1 ? vals : MaybeShuffle(std::move(vals), width, shuffled);
}

}  // namespace

float SparseInt8Scale(const std::vector<float>& values) {
  float max_abs = 0;
  for (float x : values) max_abs = std::max(max_abs, std::fabs(x));
  const float scale = max_abs / 127.0f;
  return std::isfinite(scale) ? scale : 0.0f;
}

int QuantizeSymmetricInt8(float value, float scale) {
  return static_cast<int>(std::clamp(std::nearbyint(value / scale), -127.0f, 127.0f));
}

std::string TensorCodecName(TensorCodec codec) {
  switch (codec) {
    case TensorCodec::kFp32: return "fp32";
    case TensorCodec::kFp16: return "fp16";
    case TensorCodec::kInt8: return "int8";
    case TensorCodec::kInt8PerChannel: return "int8-channel";
    case TensorCodec::kSparseFp32: return "sparse-fp32";
    case TensorCodec::kSparseFp16: return "sparse-fp16";
    case TensorCodec::kSparseInt8: return "sparse-int8";
  }
  return fmt::format("codec-{}", static_cast<int>(codec));
}

StatusOr<TensorCodec> ParseTensorCodec(std::string_view name) {
  for (uint8_t c = 0; IsKnownTensorCodec(c); ++c) {
    if (TensorCodecName(static_cast<TensorCodec>(c)) == name) return static_cast<TensorCodec>(c);
  }
  return InvalidArgumentError(fmt::format(
      "unknown tensor codec '{}' (fp32, fp16, int8, int8-channel, sparse-fp32, sparse-fp16, "
      "sparse-int8)",
      name));
}

bool IsKnownTensorCodec(uint8_t value) { return value <= 6; }

EncodedTensor EncodeTensor(TensorCodec codec, const std::vector<float>& values, int64_t dim0,
                           bool shuffled) {
  EncodedTensor out;
  const size_t n = values.size();
  switch (codec) {
    case TensorCodec::kFp32: {
      std::string data(n * 4, '\0');
      if (n > 0) std::memcpy(data.data(), values.data(), n * 4);  // Little-endian, as x86.
      static_assert(std::endian::native == std::endian::little);
      out.data = MaybeShuffle(std::move(data), 4, shuffled);
      break;
    }
    case TensorCodec::kFp16: {
      std::string data;
      data.reserve(n * 2);
      ByteWriter w(&data);
      for (float x : values) w.U16(FloatToHalf(x));
      out.data = MaybeShuffle(std::move(data), 2, shuffled);
      break;
    }
    case TensorCodec::kInt8: {
      Affine a = FitAffine(values.data(), n);
      ByteWriter(&out.params).F32(a.min);
      ByteWriter(&out.params).F32(a.scale);
      out.data.reserve(n);
      Quantize(values.data(), n, a, &out.data);
      break;
    }
    case TensorCodec::kInt8PerChannel: {
      CHECK(dim0 > 0 && n % static_cast<size_t>(dim0) == 0) << dim0 << " " << n;
      const size_t slice = n / static_cast<size_t>(dim0);
      out.data.reserve(n);
      for (int64_t c = 0; c < dim0; ++c) {
        const float* v = values.data() + static_cast<size_t>(c) * slice;
        Affine a = FitAffine(v, slice);
        ByteWriter(&out.params).F32(a.min);
        ByteWriter(&out.params).F32(a.scale);
        Quantize(v, slice, a, &out.data);
      }
      break;
    }
    case TensorCodec::kSparseFp32:
    case TensorCodec::kSparseFp16:
    case TensorCodec::kSparseInt8: EncodeSparse(codec, values, shuffled, &out); break;
  }
  return out;
}

uint64_t ParamsBytes(TensorCodec codec, int64_t dim0) {
  switch (codec) {
    case TensorCodec::kInt8: return 8;
    case TensorCodec::kInt8PerChannel:
      // Saturates instead of wrapping, so that a hostile dims[0] reads as "truncated".
      if (dim0 < 0 || static_cast<uint64_t>(dim0) > (UINT64_MAX >> 3)) return UINT64_MAX;
      return 8 * static_cast<uint64_t>(dim0);
    case TensorCodec::kSparseFp32:
    case TensorCodec::kSparseFp16: return 8;
    case TensorCodec::kSparseInt8: return 12;
    default: return 0;
  }
}

StatusOr<uint64_t> ExpectedDataBytes(TensorCodec codec, std::string_view params, uint64_t numel) {
  ByteReader r(params);
  switch (codec) {
    case TensorCodec::kFp32: return numel * 4;
    case TensorCodec::kFp16: return numel * 2;
    case TensorCodec::kInt8:
    case TensorCodec::kInt8PerChannel:
      while (r.remaining() >= 8) {
        float min = r.F32(), scale = r.F32();
        if (!std::isfinite(min) || !std::isfinite(scale) || scale < 0) {
          return InvalidArgumentError(
              fmt::format("int8 parameters min {} scale {} are not finite and >= 0", min, scale));
        }
      }
      return numel;
    case TensorCodec::kSparseFp32:
    case TensorCodec::kSparseFp16:
    case TensorCodec::kSparseInt8: {
      const uint64_t count = r.U64();
      if (count > numel) {
        return InvalidArgumentError(fmt::format("sparse count {} exceeds numel {}", count, numel));
      }
      if (numel >= (uint64_t{1} << 32)) {
        return InvalidArgumentError(fmt::format("sparse tensor of {} elements", numel));
      }
      if (codec == TensorCodec::kSparseInt8) {
        const float scale = r.F32();
        if (!std::isfinite(scale) || scale < 0) {
          return InvalidArgumentError(
              fmt::format("sparse-int8 scale {} is not finite and >= 0", scale));
        }
      }
      return count * (4 + SparseValueWidth(codec));
    }
  }
  return InvalidArgumentError(fmt::format("unknown codec {}", static_cast<int>(codec)));
}

StatusOr<std::vector<float>> DecodeTensor(TensorCodec codec, std::string_view params,
                                          std::string_view data, uint64_t numel, int64_t dim0,
                                          bool shuffled) {
  std::vector<float> values(numel, 0.0f);
  if (numel == 0) return values;  // Nothing to read (and dims[0] may be anything).
  ByteReader p(params);
  if (codec == TensorCodec::kFp32) {
    std::string raw = MaybeUnshuffle(data, 4, shuffled);
    if (numel > 0) std::memcpy(values.data(), raw.data(), numel * 4);
  } else if (codec == TensorCodec::kFp16) {
    std::string raw = MaybeUnshuffle(data, 2, shuffled);
    ByteReader r(raw);
    for (auto& v : values) v = HalfToFloat(r.U16());
  } else if (codec == TensorCodec::kInt8 || codec == TensorCodec::kInt8PerChannel) {
    const uint64_t slices = codec == TensorCodec::kInt8 ? 1 : static_cast<uint64_t>(dim0);
    const uint64_t slice = slices == 0 ? 0 : numel / slices;
    for (uint64_t c = 0; c < slices; ++c) {
      const float min = p.F32(), scale = p.F32();
      for (uint64_t i = c * slice; i < (c + 1) * slice; ++i) {
        values[i] = min + static_cast<float>(static_cast<uint8_t>(data[i])) * scale;
      }
    }
  } else if (IsSparse(codec)) {
    const uint64_t count = p.U64();
    const float scale = codec == TensorCodec::kSparseInt8 ? p.F32() : 0.0f;
    const size_t width = SparseValueWidth(codec);
    std::string gaps = MaybeUnshuffle(data.substr(0, count * 4), 4, shuffled);
    std::string vals = MaybeUnshuffle(data.substr(count * 4), width, shuffled && width > 1);
    ByteReader g(gaps), v(vals);
    uint64_t index = 0;
    for (uint64_t k = 0; k < count; ++k) {
      index += g.U32() + (k == 0 ? 0 : 1);
      if (index >= numel) {
        return InvalidArgumentError(
            fmt::format("sparse entry {} has index {} past numel {}", k, index, numel));
      }
      if (width == 4) {
        values[index] = v.F32();
      } else if (width == 2) {
        values[index] = HalfToFloat(v.U16());
      } else {
        values[index] = static_cast<float>(static_cast<int8_t>(v.U8())) * scale;
      }
    }
  }
  return values;
}

}  // namespace fedec::proto
