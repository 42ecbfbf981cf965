#include "common/models/presets.h"

#include "common/nn/parallel.h"
#include "gtest/gtest.h"

namespace fedec::models {
namespace {

int64_t Count(const std::string& name) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel(name);
  CHECK_OK(m.status());
  return (*m)->ParameterCount();
}

TEST(Presets, ParameterCountsEqualThePeersCount) {
  // /usr/bin/python3 peer/torch_models.py --count
  EXPECT_EQ(Count("wayfast"), 19127074);
  EXPECT_EQ(Count("wayfast-lite"), 1200778);
  EXPECT_EQ(Count("badgr"), 2441217);
  EXPECT_EQ(Count("badgr-lite"), 540673);
}

TEST(Presets, UnknownPresetIsNotFoundAndListsTheValidOnes) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("resnet");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kNotFound);
  EXPECT_NE(m.status().message().find("wayfast-lite"), std::string::npos);
}

TEST(Presets, BatchNormStatisticsAreNotParameters) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("wayfast");
  ASSERT_TRUE(m.ok());
  const tensor::ModelState state = (*m)->ToModelState();
  EXPECT_EQ(state.ParameterElements(), 19127074);
  const tensor::NamedTensor* rv = state.Find("u5.cb.running_var");
  ASSERT_NE(rv, nullptr);
  EXPECT_FALSE(rv->is_parameter);
  EXPECT_EQ(state.tensors.front().name, "r1.0.weight");
  EXPECT_NE(state.Find("r2.1.c1.weight"), nullptr);
  EXPECT_NE(state.Find("r3.0.down.0.weight"), nullptr);
  EXPECT_NE(state.Find("u1.t.bias"), nullptr);
  // 76.57 MB in fp32 with the running statistics (MODELS.md).
  EXPECT_NEAR(state.TotalElements() * 4 / 1e6, 76.57, 0.01);
}

TEST(Presets, PaperScaleWayfastOutputsOneMapAtTheInputSize) {
  nn::SetNumThreads(2);
  StatusOr<std::unique_ptr<Model>> m = MakeModel("wayfast");
  ASSERT_TRUE(m.ok());
  Batch b;
  b.image = Tensor({1, 3, 240, 424});
  b.depth = Tensor({1, 1, 240, 424});
  for (int64_t i = 0; i < b.image.size(); ++i) b.image[i] = static_cast<float>(i % 7) - 3.0f;
  const Tensor& y = (*m)->Forward(b);
  EXPECT_EQ(y.shape(), (nn::Shape{1, 1, 240, 424}));
  for (int64_t i = 0; i < y.size(); i += 997) ASSERT_TRUE(y[i] > 0.0f && y[i] < 1.0f);
  nn::SetNumThreads(1);
}

TEST(Presets, BadgrOutputsOneLogitPerStep) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("badgr");
  ASSERT_TRUE(m.ok());
  Batch b;
  b.image = Tensor({3, 3, 96, 128});
  b.actions = Tensor({3, 8, 2});
  EXPECT_EQ((*m)->Forward(b).shape(), (nn::Shape{3, 8}));
}

}  // namespace
}  // namespace fedec::models
