// Weight blobs: golden vectors, codec accuracy, and the malformed-blob table.
#include "proto_bin/blob_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "proto_bin/byte_io.h"
#include "proto_bin/half_float.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::proto {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;
using testing::Hex;

ModelState Tiny() {
  ModelState m;
  m.tensors.push_back(NamedTensor{"w", {2}, {1.0f, -2.0f}, true});
  m.tensors.push_back(NamedTensor{"bn.mean", {}, {0.5f}, false});
  return m;
}

ModelState RandomModel(uint32_t seed, int64_t rows = 64, int64_t cols = 100) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.05f);
  ModelState m;
  NamedTensor w{"layer.weight", {rows, cols}, std::vector<float>(rows * cols), true};
  for (auto& v : w.values) v = normal(rng);
  m.tensors.push_back(w);
  m.tensors.push_back(NamedTensor{"layer.bias", {rows}, std::vector<float>(rows, 0.1f), true});
  return m;
}

// The golden vector of PROTOCOL.md §9: Tiny() as an uncompressed, unshuffled fp32 blob.
TEST(BlobGolden, UncompressedFp32BlobIsByteExact) {
  BlobEncodeOptions o;
  o.zlib_level = 0;
  o.shuffle = false;
  std::string blob = EncodeBlob(Tiny(), BlobKind::kFull, 0, o);
  const std::string body =
      "02000000"                                      // 2 tensors
      "0100" "77" "01" "00" "01" "0200000000000000"   // "w", param, fp32, ndim 1, [2]
      "0800000000000000" "0000803f" "000000c0"        // data_len 8, 1.0, -2.0
      "0700" "626e2e6d65616e" "00" "00" "00"          // "bn.mean", stat, fp32, scalar
      "0400000000000000" "0000003f";                  // data_len 4, 0.5
  ASSERT_EQ(Hex(blob.substr(64)), body);
  EXPECT_EQ(Hex(blob.substr(0, 32)),
            "46445742" "01" "00" "0000" "0000000000000000"
            "3a00000000000000" "3a00000000000000");
  EXPECT_EQ(blob.substr(32, 32), std::string(reinterpret_cast<const char*>(
                                                 Sha256Of(testing::Unhex(body)).data()), 32));
}

TEST(BlobGolden, HalfFloatConversionMatchesIeeeVectors) {
  EXPECT_EQ(FloatToHalf(1.0f), 0x3c00);
  EXPECT_EQ(FloatToHalf(-2.0f), 0xc000);
  EXPECT_EQ(FloatToHalf(65504.0f), 0x7bff);
  EXPECT_EQ(FloatToHalf(65520.0f), 0x7c00);  // Rounds up to infinity.
  EXPECT_EQ(FloatToHalf(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(FloatToHalf(std::ldexp(1.0f, -26)), 0x0000);
  EXPECT_EQ(FloatToHalf(0.1f), 0x2e66);
  EXPECT_EQ(FloatToHalf(1.0f + std::ldexp(1.0f, -11)), 0x3c00);  // Tie to even.
  EXPECT_TRUE(std::isnan(HalfToFloat(FloatToHalf(NAN))));
  // Exact on every CPU: every half is a float, and 0x3555 is exactly 0.333251953125.
  EXPECT_EQ(HalfToFloat(0x3555), 0.333251953125f);
  for (uint32_t h = 0; h < 0x7c00; ++h) {
    ASSERT_EQ(FloatToHalf(HalfToFloat(static_cast<uint16_t>(h))), h) << h;
  }
}

TEST(BlobGolden, Int8TensorIsByteExact) {
  EncodedTensor e = EncodeTensor(TensorCodec::kInt8, {0.0f, 255.0f, 51.0f}, 3, false);
  EXPECT_EQ(Hex(e.params), "00000000" "0000803f");  // min 0, scale 1
  EXPECT_EQ(Hex(e.data), "00ff33");
}

TEST(BlobGolden, SparseTensorIsByteExact) {
  EncodedTensor e = EncodeTensor(TensorCodec::kSparseFp16, {0, 1.0f, 0, 0, -2.0f}, 5, false);
  EXPECT_EQ(Hex(e.params), "0200000000000000");
  EXPECT_EQ(Hex(e.data), "01000000" "02000000" "003c" "00c0");  // gaps 1, 2; values
}

// sparse-int8: scale = max |v| / 127 = 2/127 (0x3c810204), q = round(v / scale).
TEST(BlobGolden, SparseInt8TensorIsByteExact) {
  EncodedTensor e = EncodeTensor(TensorCodec::kSparseInt8, {0, 1.0f, 0, 0, -2.0f}, 5, false);
  EXPECT_EQ(Hex(e.params), "0200000000000000" "0402813c");  // count 2, scale 2/127
  EXPECT_EQ(Hex(e.data), "01000000" "02000000" "40" "81");  // gaps 1, 2; q 64, -127
  StatusOr<std::vector<float>> back =
      DecodeTensor(TensorCodec::kSparseInt8, e.params, e.data, 5, 5, false);
  ASSERT_TRUE(back.ok()) << back.status();
  // FLOAT_EQ (4 ulp) suffices on every CPU: each value decodes as one product q * scale (both).
  EXPECT_FLOAT_EQ((*back)[1], 64 * (2.0f / 127));
  EXPECT_FLOAT_EQ((*back)[4], -2.0f);
  EXPECT_EQ((*back)[0], 0.0f);
}

TEST(Blob, SparseInt8BlobsAreVersion2AndOthersStayVersion1) {
  BlobEncodeOptions o;
  o.codec = TensorCodec::kSparseInt8;
  const std::string v2 = EncodeBlob(RandomModel(3), BlobKind::kUpdate, 1, o);
  EXPECT_EQ(static_cast<uint8_t>(v2[4]), 2);
  ASSERT_TRUE(DecodeBlob(v2).ok());
  o.codec = TensorCodec::kSparseFp16;
  EXPECT_EQ(static_cast<uint8_t>(EncodeBlob(RandomModel(3), BlobKind::kUpdate, 1, o)[4]), 1);
  // The same body under a version-1 header is refused: version 1 has no codec 6.
  o.codec = TensorCodec::kSparseInt8;
  o.zlib_level = 0;
  std::string v1 = EncodeBlob(RandomModel(3), BlobKind::kUpdate, 1, o);
  v1[4] = 1;
  StatusOr<Blob> refused = DecodeBlob(v1);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("unknown codec 6 in a version-1 blob"),
            std::string::npos)
      << refused.status();
}

TEST(Blob, EveryCodecRoundTripsWithinItsPrecision) {
  const ModelState m = RandomModel(1);
  struct Case { TensorCodec codec; double max_error; };
  for (Case c : {Case{TensorCodec::kFp32, 0.0}, Case{TensorCodec::kFp16, 1e-4},
                 Case{TensorCodec::kInt8, 0.2 / 255 * 0.51 * 2},
                 Case{TensorCodec::kInt8PerChannel, 0.2 / 255 * 0.51 * 2},
                 Case{TensorCodec::kSparseFp32, 0.0}, Case{TensorCodec::kSparseFp16, 1e-4},
                 Case{TensorCodec::kSparseInt8, 0.25 / 127 * 0.51}}) {
    for (bool shuffle : {false, true}) {
      BlobEncodeOptions o;
      o.codec = c.codec;
      o.shuffle = shuffle;
      StatusOr<Blob> blob = DecodeBlob(EncodeBlob(m, BlobKind::kUpdate, 7, o));
      ASSERT_TRUE(blob.ok()) << blob.status();
      EXPECT_EQ(blob->kind, BlobKind::kUpdate);
      EXPECT_EQ(blob->base_round, 7u);
      ASSERT_TRUE(blob->state.CheckSameLayout(m).ok());
      double worst = 0;
      for (size_t i = 0; i < m.tensors[0].values.size(); ++i) {
        worst = std::max(worst, double(std::fabs(m.tensors[0].values[i] -
                                                 blob->state.tensors[0].values[i])));
      }
      EXPECT_LE(worst, c.max_error) << TensorCodecName(c.codec);
      EXPECT_EQ(blob->state.tensors[1], m.tensors[1]);  // Small tensors stay fp32.
      EXPECT_EQ(blob->tensors[0].codec, c.codec);
    }
  }
}

TEST(Blob, Int8ShrinksARandomModelAboutFourTimes) {
  const ModelState m = RandomModel(2, 256, 256);
  BlobEncodeOptions o;
  const size_t fp32 = EncodeBlob(m, BlobKind::kFull, 0, o).size();
  o.codec = TensorCodec::kInt8;
  const size_t int8 = EncodeBlob(m, BlobKind::kFull, 0, o).size();
  EXPECT_GT(double(fp32) / double(int8), 3.5);
}

// The malformed-blob table: each corruption is rejected with an error, never a crash.
class MalformedBlob : public ::testing::Test {
 protected:
  std::string Valid(int zlib_level = 0) {
    BlobEncodeOptions o;
    o.zlib_level = zlib_level;
    o.shuffle = false;
    return EncodeBlob(Tiny(), BlobKind::kFull, 0, o);
  }
  // Rewrites the raw body and fixes up lengths and digest, to reach the record checks.
  std::string WithBody(const std::string& body) {
    std::string blob = Valid().substr(0, 64) + body;
    std::string len;
    ByteWriter(&len).U64(body.size());
    blob.replace(16, 8, len);
    blob.replace(24, 8, len);
    auto digest = Sha256Of(body);
    blob.replace(32, 32, std::string(reinterpret_cast<const char*>(digest.data()), 32));
    return blob;
  }
  void ExpectRejected(const std::string& blob, BlobDecodeOptions o = {}) {
    StatusOr<Blob> b = DecodeBlob(blob, o);
    EXPECT_FALSE(b.ok());
  }
};

TEST_F(MalformedBlob, ShorterThanHeader) { ExpectRejected(Valid().substr(0, 63)); }
TEST_F(MalformedBlob, BadMagic) { std::string b = Valid(); b[0] = 'X'; ExpectRejected(b); }
TEST_F(MalformedBlob, UnknownVersion) { std::string b = Valid(); b[4] = 3; ExpectRejected(b); }
TEST_F(MalformedBlob, VersionZero) { std::string b = Valid(); b[4] = 0; ExpectRejected(b); }
TEST_F(MalformedBlob, UnknownKind) { std::string b = Valid(); b[5] = 9; ExpectRejected(b); }
TEST_F(MalformedBlob, ReservedFlags) { std::string b = Valid(); b[6] = 4; ExpectRejected(b); }
TEST_F(MalformedBlob, TruncatedBody) { std::string b = Valid(); ExpectRejected(b.substr(0, b.size() - 1)); }
TEST_F(MalformedBlob, ExtraByteAfterBody) { ExpectRejected(Valid() + "x"); }
TEST_F(MalformedBlob, DigestMismatch) { std::string b = Valid(); b.back() ^= 1; ExpectRejected(b); }
TEST_F(MalformedBlob, RawBodyOverCap) {
  BlobDecodeOptions o;
  o.max_raw_body_bytes = 10;
  ExpectRejected(Valid(6), o);
}
TEST_F(MalformedBlob, CompressedBodyWithWrongRawLen) {
  std::string b = Valid(6);
  b[16] = static_cast<char>(b[16] + 1);
  ExpectRejected(b);
}
TEST_F(MalformedBlob, TooManyTensors) { ExpectRejected(WithBody(testing::Unhex("ffffffff"))); }
TEST_F(MalformedBlob, TrailingBytesInBody) {
  ExpectRejected(WithBody(Valid().substr(64) + "z"));
}
TEST_F(MalformedBlob, DimensionProductOverflows) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "00" "02"
                                         "ffffffffffffff7f" "ffffffffffffff7f")));
}
TEST_F(MalformedBlob, NegativeDimension) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "00" "01"
                                         "ffffffffffffffff" "0000000000000000")));
}
TEST_F(MalformedBlob, ElementCountOverCapBeforeAllocating) {
  // A sparse tensor of 2^27 elements with no entries: tiny on the wire, 512 MiB decoded.
  BlobDecodeOptions o;
  o.max_total_elements = 1 << 20;
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "05" "01"
                                         "0000000800000000" "0000000000000000"
                                         "0000000000000000")),
                 o);
}
TEST_F(MalformedBlob, DataLenDisagreesWithShape) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "00" "01"
                                         "0200000000000000" "0400000000000000" "0000803f")));
}
TEST_F(MalformedBlob, UnknownCodec) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "09" "00"
                                         "0000000000000000")));
}
TEST_F(MalformedBlob, TooManyDimensions) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "00" "09")));
}
TEST_F(MalformedBlob, SparseIndexPastNumel) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "05" "01"
                                         "0400000000000000" "0100000000000000"
                                         "0600000000000000" "07000000" "003c")));
}
TEST_F(MalformedBlob, SparseCountAboveNumel) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "05" "01"
                                         "0100000000000000" "0200000000000000"
                                         "0c00000000000000" "0000000000000000" "003c003c")));
}
TEST_F(MalformedBlob, NonFiniteInt8Scale) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "02" "01"
                                         "0100000000000000" "00000000" "0000807f"
                                         "0100000000000000" "05")));
}
TEST_F(MalformedBlob, PerChannelDim0WhoseParamsLengthWouldOverflowIsRejectedQuickly) {
  // dims [2^61, 0]: numel 0, and 8 * dims[0] wraps to 0 in u64 (found by the fuzzer, where
  // it looped over 2^61 channels).
  ExpectRejected(WithBody(testing::Unhex("01000000" "0100" "77" "01" "03" "02"
                                         "0000000000000020" "0000000000000000"
                                         "0000000000000000")));
}
TEST_F(MalformedBlob, DuplicateTensorNames) {
  std::string record = testing::Unhex("0100" "77" "01" "00" "00" "0400000000000000" "0000803f");
  ExpectRejected(WithBody(testing::Unhex("02000000") + record + record));
}
TEST_F(MalformedBlob, EmptyName) {
  ExpectRejected(WithBody(testing::Unhex("01000000" "0000" "01" "00" "00" "0400000000000000"
                                         "0000803f")));
}

}  // namespace
}  // namespace fedec::proto
