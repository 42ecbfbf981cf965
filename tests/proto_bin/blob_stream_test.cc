// BlobStreamDecoder against DecodeBlob: the same tensors whatever the piece sizes, and the
// same verdict for every mutant of a blob (each byte flipped, truncations, extra bytes).
#include "proto_bin/blob_stream.h"

#include <gtest/gtest.h>

#include <random>

#include "proto_bin/blob_format.h"

namespace fedec::proto {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;

ModelState Model(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.05f);
  ModelState m;
  NamedTensor w{"conv.weight", {40, 3, 3, 3}, std::vector<float>(40 * 27), true};
  for (auto& v : w.values) v = normal(rng);
  m.tensors.push_back(w);
  m.tensors.push_back(NamedTensor{"conv.bias", {40}, std::vector<float>(40, 0.1f), true});
  NamedTensor fc{"fc.weight", {10, 200}, std::vector<float>(2000), true};
  for (auto& v : fc.values) v = normal(rng);
  m.tensors.push_back(fc);
  return m;
}

// Feeds `blob` in pieces of `piece` bytes; the tensors, or the first error.
StatusOr<ModelState> Stream(std::string_view blob, size_t piece) {
  ModelState out;
  BlobStreamDecoder decoder(blob.size(), [&](size_t, const BlobTensorInfo&, NamedTensor t) {
    out.tensors.push_back(std::move(t));
    return OkStatus();
  });
  for (size_t at = 0; at < blob.size(); at += piece) {
    RETURN_IF_ERROR(decoder.Feed(blob.substr(at, piece)));
  }
  RETURN_IF_ERROR(decoder.Finish());
  return out;
}

TEST(BlobStream, GivesDecodeBlobsTensorsWhateverThePieceSize) {
  for (TensorCodec codec : {TensorCodec::kFp32, TensorCodec::kFp16, TensorCodec::kInt8,
                            TensorCodec::kInt8PerChannel, TensorCodec::kSparseFp16,
                            TensorCodec::kSparseInt8}) {
    for (int zlib_level : {0, 6}) {
      BlobEncodeOptions o;
      o.codec = codec;
      o.zlib_level = zlib_level;
      const std::string blob = EncodeBlob(Model(1), BlobKind::kUpdate, 3, o);
      StatusOr<Blob> whole = DecodeBlob(blob);
      ASSERT_TRUE(whole.ok()) << whole.status();
      for (size_t piece : {size_t{1}, size_t{7}, size_t{64}, size_t{1000}, blob.size()}) {
        StatusOr<ModelState> streamed = Stream(blob, piece);
        ASSERT_TRUE(streamed.ok()) << TensorCodecName(codec) << " piece " << piece << ": "
                                   << streamed.status();
        EXPECT_EQ(streamed->tensors, whole->state.tensors)
            << TensorCodecName(codec) << " zlib " << zlib_level << " piece " << piece;
      }
    }
  }
}

TEST(BlobStream, ReportsTheHeaderAfterItsSixtyFourBytes) {
  const std::string blob = EncodeBlob(Model(2), BlobKind::kUpdate, 9);
  BlobStreamDecoder decoder(blob.size(), [](size_t, const BlobTensorInfo&, NamedTensor) {
    return OkStatus();
  });
  ASSERT_TRUE(decoder.Feed(std::string_view(blob).substr(0, 63)).ok());
  EXPECT_FALSE(decoder.header().has_value());
  ASSERT_TRUE(decoder.Feed(std::string_view(blob).substr(63, 1)).ok());
  ASSERT_TRUE(decoder.header().has_value());
  EXPECT_EQ(decoder.header()->kind, BlobKind::kUpdate);
  EXPECT_EQ(decoder.header()->base_round, 9u);
}

// Every single-byte corruption, every truncation and an extra byte: the stream refuses
// exactly what DecodeBlob refuses (a flip the decoder cannot see, such as in a value of an
// unchecked body, fails both on the SHA-256).
TEST(BlobStream, RefusesExactlyWhatDecodeBlobRefuses) {
  ModelState small;
  small.tensors.push_back(NamedTensor{"w", {3, 2}, {1, -2, 0, 0.5f, 0, 3}, true});
  small.tensors.push_back(NamedTensor{"b", {2}, {0.25f, 0}, false});
  for (int zlib_level : {0, 6}) {
    BlobEncodeOptions o;
    o.min_lossy_elements = 1;
    o.codec = TensorCodec::kSparseInt8;
    o.zlib_level = zlib_level;
    const std::string good = EncodeBlob(small, BlobKind::kUpdate, 1, o);
    std::vector<std::string> mutants;
    for (size_t i = 0; i < good.size(); ++i) {
      for (uint8_t mask : {0x01, 0x80, 0xff}) {
        std::string m = good;
        m[i] = static_cast<char>(m[i] ^ mask);
        mutants.push_back(m);
      }
      mutants.push_back(good.substr(0, i));
    }
    mutants.push_back(good + "x");
    for (const std::string& m : mutants) {
      const bool whole_ok = DecodeBlob(m).ok();
      for (size_t piece : {size_t{1}, size_t{5}, m.size() + 1}) {
        StatusOr<ModelState> streamed = Stream(m, std::max<size_t>(piece, 1));
        EXPECT_EQ(streamed.ok(), whole_ok)
            << "zlib " << zlib_level << " size " << m.size() << " piece " << piece << ": "
            << (streamed.ok() ? std::string("accepted") : streamed.status().ToString());
      }
    }
  }
}

TEST(BlobStream, RefusesBytesPastTheDeclaredSizeAndAnEarlyFinish) {
  const std::string blob = EncodeBlob(Model(3), BlobKind::kFull, 0);
  BlobStreamDecoder decoder(blob.size() - 1, [](size_t, const BlobTensorInfo&, NamedTensor) {
    return OkStatus();
  });
  EXPECT_FALSE(decoder.Feed(blob).ok());
  BlobStreamDecoder early(blob.size(), [](size_t, const BlobTensorInfo&, NamedTensor) {
    return OkStatus();
  });
  ASSERT_TRUE(early.Feed(std::string_view(blob).substr(0, blob.size() / 2)).ok());
  EXPECT_FALSE(early.Finish().ok());
}

TEST(BlobStream, AnErrorFromTheSinkStopsTheDecoding) {
  const std::string blob = EncodeBlob(Model(4), BlobKind::kFull, 0);
  int calls = 0;
  BlobStreamDecoder decoder(blob.size(), [&](size_t, const BlobTensorInfo&, NamedTensor) {
    ++calls;
    return InvalidArgumentError("no thanks");
  });
  Status s = decoder.Feed(blob);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(calls, 1);
  EXPECT_FALSE(decoder.Finish().ok());
}

}  // namespace
}  // namespace fedec::proto
