#include "proto_bin/update_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "proto_bin/blob_file.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/half_float.h"

namespace fedec::proto {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;

ModelState Random(uint32_t seed, float scale, int64_t n = 10000) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, scale);
  ModelState m;
  NamedTensor big{"big", {n}, std::vector<float>(n), true};
  for (auto& v : big.values) v = normal(rng);
  m.tensors.push_back(big);
  m.tensors.push_back(NamedTensor{"small", {3}, {normal(rng), normal(rng), normal(rng)}, false});
  return m;
}

TEST(Delta, ApplyDeltaInvertsComputeDelta) {
  ModelState base = Random(1, 1.0f), local = Random(2, 1.0f);
  StatusOr<ModelState> delta = ComputeDelta(local, base);
  ASSERT_TRUE(delta.ok());
  StatusOr<ModelState> back = ApplyDelta(base, *delta);
  ASSERT_TRUE(back.ok());
  for (size_t i = 0; i < local.tensors[0].values.size(); ++i) {
    ASSERT_NEAR(back->tensors[0].values[i], local.tensors[0].values[i], 1e-6);
  }
}

TEST(Delta, RejectsADifferentLayout) {
  ModelState a = Random(1, 1.0f), b = Random(1, 1.0f, 99);
  EXPECT_FALSE(ComputeDelta(a, b).ok());
  EXPECT_FALSE(ApplyDelta(a, b).ok());
}

TEST(TopK, KeepsExactlyKLargestEntriesPerTensor) {
  TopKCompressor topk({0.01, /*fp16_values=*/false, 1024});
  ModelState delta = Random(3, 1.0f);
  ModelState sent = topk.Compress(delta);
  int kept = 0;
  float smallest_kept = INFINITY, largest_dropped = 0;
  for (size_t i = 0; i < delta.tensors[0].values.size(); ++i) {
    const float s = sent.tensors[0].values[i], d = delta.tensors[0].values[i];
    if (s != 0) {
      ++kept;
      // Exact on every CPU: top-k copies each kept entry from the delta.
      EXPECT_EQ(s, d);
      smallest_kept = std::min(smallest_kept, std::fabs(d));
    } else {
      largest_dropped = std::max(largest_dropped, std::fabs(d));
    }
  }
  EXPECT_EQ(kept, 100);
  EXPECT_GE(smallest_kept, largest_dropped);
  EXPECT_EQ(sent.tensors[1], delta.tensors[1]);  // Small tensors go whole.
}

TEST(TopK, TiesDoNotCrowdOutLargerEntries) {
  TopKCompressor topk({0.5, false, 1});
  ModelState d;
  d.tensors.push_back(NamedTensor{"t", {4}, {1.0f, 1.0f, 1.0f, 5.0f}, true});
  ModelState sent = topk.Compress(d);
  EXPECT_EQ(sent.tensors[0].values, (std::vector<float>{1.0f, 0.0f, 0.0f, 5.0f}));
}

// Error feedback: what was not sent is carried into the next round, so after any number
// of rounds (sum of sent) + residual == sum of deltas.
TEST(TopK, ErrorFeedbackConservesTheUpdate) {
  TopKCompressor topk({0.05, /*fp16_values=*/true, 1024});
  std::vector<double> total_delta(10000, 0.0), total_sent(10000, 0.0);
  for (uint32_t round = 0; round < 5; ++round) {
    ModelState delta = Random(10 + round, 0.01f);
    ModelState sent = topk.Compress(delta);
    for (size_t i = 0; i < 10000; ++i) {
      total_delta[i] += delta.tensors[0].values[i];
      total_sent[i] += sent.tensors[0].values[i];
      // Exact on every CPU: sent values are halves; rounding a half to half is exact.
      EXPECT_EQ(sent.tensors[0].values[i], RoundToHalf(sent.tensors[0].values[i]));
    }
  }
  for (size_t i = 0; i < 10000; ++i) {
    ASSERT_NEAR(total_sent[i] + topk.residual().tensors[0].values[i], total_delta[i], 1e-5);
  }
}

TEST(TopK, SparseBlobOfTheUpdateIsLosslessAndSmall) {
  TopKCompressor topk({0.01, true, 1024});
  ModelState sent = topk.Compress(Random(4, 0.01f, 100000));
  BlobEncodeOptions o;
  o.codec = TensorCodec::kSparseFp16;
  std::string sparse = EncodeBlob(sent, BlobKind::kUpdate, 3, o);
  StatusOr<Blob> back = DecodeBlob(sparse);
  ASSERT_TRUE(back.ok()) << back.status();
  // Exact on every CPU: the sent values are halves, which sparse-fp16 stores losslessly.
  EXPECT_EQ(back->state, sent);
  const size_t fp32 = EncodeBlob(Random(4, 0.01f, 100000), BlobKind::kUpdate, 3, {}).size();
  EXPECT_GT(double(fp32) / double(sparse.size()), 20.0);
}

// int8 values: each tensor's kept entries sit on one symmetric grid of 255 levels, the
// rounding goes into the residual, and the kSparseInt8 blob rebuilds what was sent.
TEST(TopK, Int8ValuesAreOnTheTensorsGridAndTheBlobRebuildsThem) {
  TopKOptions options;
  options.density = 0.1;
  options.int8_values = true;
  TopKCompressor topk(options);
  std::vector<double> total_delta(10000, 0.0), total_sent(10000, 0.0);
  ModelState sent;
  for (uint32_t round = 0; round < 3; ++round) {
    ModelState delta = Random(20 + round, 0.01f);
    sent = topk.Compress(delta);
    float max_abs = 0;
    int kept = 0;
    for (float v : sent.tensors[0].values) {
      max_abs = std::max(max_abs, std::fabs(v));
      kept += v != 0;
    }
    EXPECT_LE(kept, 1000);
    const float scale = max_abs / 127;
    for (size_t i = 0; i < 10000; ++i) {
      const float v = sent.tensors[0].values[i];
      EXPECT_NEAR(v / scale, std::nearbyint(v / scale), 1e-3) << i;
      total_delta[i] += delta.tensors[0].values[i];
      total_sent[i] += v;
    }
  }
  for (size_t i = 0; i < 10000; ++i) {
    ASSERT_NEAR(total_sent[i] + topk.residual().tensors[0].values[i], total_delta[i], 1e-6);
  }
  BlobEncodeOptions o;
  o.codec = TensorCodec::kSparseInt8;
  StatusOr<Blob> back = DecodeBlob(EncodeBlob(sent, BlobKind::kUpdate, 3, o));
  ASSERT_TRUE(back.ok()) << back.status();
  for (size_t i = 0; i < 10000; ++i) {
    const float v = sent.tensors[0].values[i];
    ASSERT_NEAR(back->state.tensors[0].values[i], v, 1e-6f * std::fabs(v)) << i;
  }
}

TEST(BlobFile, WriteThenReadGivesTheSameModel) {
  const std::string path = ::testing::TempDir() + "/blob_file_test.fdwb";
  ModelState m = Random(5, 1.0f);
  ASSERT_TRUE(WriteBlobFile(path, m).ok());
  StatusOr<ModelState> back = ReadBlobFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  // Exact on every CPU: the blob file keeps the fp32 bytes; reading them back is a copy.
  EXPECT_EQ(*back, m);
  EXPECT_FALSE(ReadBlobFile(path + ".missing").ok());
}

}  // namespace
}  // namespace fedec::proto
