#include "common/embed/embedder.h"

#include "gtest/gtest.h"

namespace fedec::embed {
namespace {

// Embeds a sample as (its colour's first byte, 1).
class ByteEmbedder final : public Embedder {
 public:
  std::string name() const override { return "byte"; }
  int dim() const override { return 2; }
  StatusOr<std::vector<float>> Embed(const data::Sample& s) override {
    return std::vector<float>{static_cast<float>(s.color.at<cv::Vec3b>(0, 0)[0]), 1.0f};
  }
};

class ListSource final : public data::SampleSource {
 public:
  explicit ListSource(std::vector<int> values, int broken = -1)
      : values_(std::move(values)), broken_(broken) {}
  size_t size() const override { return values_.size(); }
  StatusOr<data::Sample> Get(size_t i) const override {
    if (static_cast<int>(i) == broken_) return DataLossError("file 'color/7.png' is corrupt");
    data::Sample s;
    s.color = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(values_[i]));
    return s;
  }

 private:
  std::vector<int> values_;
  int broken_;
};

TEST(MeanEmbedding, AveragesTheSamples) {
  ByteEmbedder e;
  auto mean = MeanEmbedding(ListSource({2, 4, 9}), e);
  ASSERT_TRUE(mean.ok());
  EXPECT_FLOAT_EQ((*mean)[0], 5.0f);
  EXPECT_FLOAT_EQ((*mean)[1], 1.0f);
}

TEST(MeanEmbedding, HonoursMaxSamplesAndReportsProgress) {
  ByteEmbedder e;
  size_t last = 0;
  auto mean = MeanEmbedding(ListSource({2, 4, 9}), e, 2, [&](size_t done, size_t total) {
    last = done;
    EXPECT_EQ(total, 2u);
  });
  ASSERT_TRUE(mean.ok());
  EXPECT_FLOAT_EQ((*mean)[0], 3.0f);
  EXPECT_EQ(last, 2u);
}

TEST(MeanEmbedding, RejectsAnEmptySourceAndNamesABrokenSample) {
  ByteEmbedder e;
  EXPECT_FALSE(MeanEmbedding(ListSource({}), e).ok());
  auto broken = MeanEmbedding(ListSource({1, 2, 3}, 1), e);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("sample 1"), std::string::npos);
  EXPECT_NE(broken.status().message().find("color/7.png"), std::string::npos);
}

TEST(MakeEmbedder, KnowsImagestatsAndRejectsUnknownSpecs) {
  auto e = MakeEmbedder("imagestats");
  ASSERT_TRUE(e.ok());
  EXPECT_EQ((*e)->name(), "imagestats");
  auto bad = MakeEmbedder("resnet");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("onnx:PATH"), std::string::npos);
  auto missing = MakeEmbedder("onnx:/nonexistent/model.onnx");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/model.onnx"), std::string::npos);
}

TEST(EmbeddingDistance, IsEuclidean) { EXPECT_FLOAT_EQ(EmbeddingDistance({0, 3}, {4, 0}), 5.0f); }

}  // namespace
}  // namespace fedec::embed
