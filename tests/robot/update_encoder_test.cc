// EncodeUpdate's codec names: NAME@DENSITY specs, and topk8 as a version-2 sparse-int8 blob.
#include "robot/update_encoder.h"

#include <gtest/gtest.h>

#include <random>

#include "proto_bin/blob_format.h"

namespace fedec::robot {
namespace {

TEST(ParseUpdateCodec, TakesANameOrATopKNameWithItsDensity) {
  StatusOr<UpdateCodecOptions> plain = ParseUpdateCodec("int8", 0.01);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->codec, "int8");
  // Exact on every CPU: without @ the density is the 0.01 passed in, copied.
  EXPECT_DOUBLE_EQ(plain->topk_density, 0.01);
  StatusOr<UpdateCodecOptions> dense = ParseUpdateCodec("topk8@0.3", 0.01);
  ASSERT_TRUE(dense.ok());
  EXPECT_EQ(dense->codec, "topk8");
  // Exact on every CPU: strtod rounds "0.3" correctly, to the literal's double.
  EXPECT_DOUBLE_EQ(dense->topk_density, 0.3);
  for (const char* bad : {"int4", "int8@0.1", "topk@", "topk@0", "topk@1.5", "topk@x", "topk@0.1x",
                          ""}) {
    EXPECT_FALSE(ParseUpdateCodec(bad, 0.01).ok()) << bad;
  }
}

TEST(EncodeUpdate, Topk8SendsTheDensityAsSparseInt8InABlobOfVersion2) {
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  tensor::ModelState base;
  base.tensors.push_back(tensor::NamedTensor{"w", {100, 100}, std::vector<float>(10000), true});
  tensor::ModelState local = base;
  for (float& v : local.tensors[0].values) v = 0.01f * normal(rng);
  std::optional<tensor::ModelState> residual;
  StatusOr<std::string> blob = EncodeUpdate(local, base, 3, {"topk8", 0.2}, &residual);
  ASSERT_TRUE(blob.ok()) << blob.status();
  EXPECT_EQ(static_cast<uint8_t>((*blob)[4]), 2);
  StatusOr<proto::Blob> decoded = proto::DecodeBlob(*blob);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(decoded->tensors[0].codec, proto::TensorCodec::kSparseInt8);
  EXPECT_EQ(decoded->base_round, 3u);
  int sent = 0;
  for (float v : decoded->state.tensors[0].values) sent += v != 0;
  EXPECT_GT(sent, 1900);  // 2000 kept; a few round to q = 0 and stay in the residual.
  EXPECT_LE(sent, 2000);
  ASSERT_TRUE(residual.has_value());
}

}  // namespace
}  // namespace fedec::robot
