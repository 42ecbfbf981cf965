#include "common/models/trainer.h"

#include <array>
#include <cmath>
#include <limits>

#include "common/nn/parallel.h"
#include "gtest/gtest.h"
#include "tests/common/models/memory_source.h"

namespace fedec::models {
namespace {

TrainOptions Options(int epochs, int batch_size, float lr, uint64_t seed, double val = 0.2) {
  TrainOptions o;
  o.epochs = epochs;
  o.batch_size = batch_size;
  o.learning_rate = lr;
  o.seed = seed;
  o.validation_fraction = val;
  return o;
}

PresetInfo Preset(const char* name) {
  StatusOr<PresetInfo> p = FindPreset(name);
  CHECK_OK(p.status());
  return *p;
}

testing::MemorySource BadgrSource(int n) {
  testing::MemorySource src;
  for (int i = 0; i < n; ++i) src.samples.push_back(testing::BadgrSample(48, 64, 8, i % 2 == 0));
  return src;
}

TEST(SplitIndices, HoldsOutTheFractionAndCoversEveryIndexOnce) {
  std::vector<size_t> train, val;
  SplitIndices(10, 0.2, 3, &train, &val);
  EXPECT_EQ(val.size(), 2u);
  EXPECT_EQ(train.size(), 8u);
  std::vector<size_t> all = train;
  all.insert(all.end(), val.begin(), val.end());
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i < 10; ++i) EXPECT_EQ(all[i], i);
  std::vector<size_t> train2, val2;
  SplitIndices(10, 0.2, 3, &train2, &val2);
  EXPECT_EQ(val, val2);  // Seeded.
}

TEST(Trainer, BadgrLossFallsOverEpochsAndReportsValidation) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("badgr-lite", 1);
  ASSERT_TRUE(m.ok());
  const testing::MemorySource src = BadgrSource(20);
  std::vector<std::string> lines;
  TrainOptions o = Options(12, 8, 2e-3f, 5);
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  Trainer trainer(m->get(), Preset("badgr-lite"), o);
  StatusOr<TrainReport> r = trainer.Train(src);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->epochs.size(), 12u);
  EXPECT_EQ(r->train_samples, 16);
  EXPECT_EQ(r->val_samples, 4);
  EXPECT_EQ(r->epochs[0].steps, 2);
  EXPECT_LT(r->epochs.back().train_loss, 0.5 * r->epochs.front().train_loss);
  ASSERT_TRUE(r->epochs.back().val_loss.has_value());
  EXPECT_LT(*r->epochs.back().val_loss, 0.5 * *r->epochs.front().val_loss);
  ASSERT_EQ(lines.size(), 12u);
  EXPECT_NE(lines[0].find("epoch 1/12"), std::string::npos) << lines[0];
}

TEST(Trainer, WayfastLiteTrainsAnEpochWithAugmentation) {
  nn::SetNumThreads(2);
  StatusOr<std::unique_ptr<Model>> m = MakeModel("wayfast-lite", 2);
  ASSERT_TRUE(m.ok());
  testing::MemorySource src;
  for (int i = 0; i < 5; ++i) src.samples.push_back(testing::WayfastSample(96, 128, i % 2 == 0));
  TrainOptions o = Options(2, 2, 1e-3f, 1);
  Trainer trainer(m->get(), Preset("wayfast-lite"), o);
  StatusOr<TrainReport> r = trainer.Train(src);
  nn::SetNumThreads(1);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->epochs[0].steps, 2);  // 4 training samples.
  EXPECT_TRUE(std::isfinite(r->epochs[1].train_loss));
  EXPECT_TRUE(r->epochs[1].val_loss.has_value());
}

// WayFAST's w_bin come from the training split once (the reference's prepare_weights),
// not from each batch: after Train the model holds the split's weights.
TEST(Trainer, WayfastLossWeightsComeFromTheWholeTrainingSplit) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("wayfast-lite", 2);
  ASSERT_TRUE(m.ok());
  testing::MemorySource src;
  for (int i = 0; i < 4; ++i) src.samples.push_back(testing::WayfastSample(96, 128, i % 2 == 0));
  EXPECT_EQ((*m)->LossWeights(), std::vector<float>(5, 1.0f));  // Until trained.
  Trainer trainer(m->get(), Preset("wayfast-lite"), Options(1, 2, 1e-3f, 1, /*val=*/0));
  ASSERT_TRUE(trainer.Train(src).ok());
  StatusOr<std::vector<float>> want =
      ComputeLossWeights(Preset("wayfast-lite"), src, {0, 1, 2, 3});
  ASSERT_TRUE(want.ok()) << want.status();
  EXPECT_EQ((*m)->LossWeights(), *want);  // The same arithmetic on the same pixels.
  double weighted = 0;  // sum_b w_b * share_b = 5 * 0.02 over the non-empty bins.
  StatusOr<std::array<double, nn::kWayfastBins>> counts =
      WayfastPathBinCounts(Preset("wayfast-lite"), src, {0, 1, 2, 3});
  ASSERT_TRUE(counts.ok());
  double total = 0;
  int nonempty = 0;
  for (double c : *counts) total += c, nonempty += c > 0;
  for (size_t b = 0; b < 5; ++b) weighted += (*want)[b] * (*counts)[b] / total;
  EXPECT_NEAR(weighted, 0.02 * nonempty, 1e-5);
  EXPECT_TRUE(ComputeLossWeights(Preset("badgr-lite"), BadgrSource(2), {0, 1})->empty());
  EXPECT_FALSE((*m)->SetLossWeights({1, 2}).ok());
  EXPECT_FALSE((*m)->SetLossWeights({1, 1, -1, 1, 1}).ok());
}

TEST(Trainer, NonFiniteLossIsAClearErrorAndNeverReachesTheWeights) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("badgr-lite", 1);
  ASSERT_TRUE(m.ok());
  tensor::ModelState state = (*m)->ToModelState();
  state.tensors.back().values[0] = std::numeric_limits<float>::quiet_NaN();  // head.2.bias
  ASSERT_TRUE((*m)->LoadModelState(state).ok());
  const testing::MemorySource src = BadgrSource(4);
  Trainer trainer(m->get(), Preset("badgr-lite"), Options(1, 2, 1e-4f, 0));
  StatusOr<TrainReport> r = trainer.Train(src);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("epoch 1 step 1: loss is"), std::string::npos)
      << r.status();
  EXPECT_NE(r.status().message().find("nan"), std::string::npos) << r.status();
  // Only the poisoned value is non-finite: no update ran.
  const tensor::ModelState after = (*m)->ToModelState();
  EXPECT_EQ(after.tensors[0].values, state.tensors[0].values);
}

TEST(Trainer, UnreadableSampleIsReportedWithItsIndex) {
  StatusOr<std::unique_ptr<Model>> m = MakeModel("badgr-lite", 1);
  ASSERT_TRUE(m.ok());
  testing::MemorySource src = BadgrSource(4);
  src.samples[2].color = cv::Mat();
  Trainer trainer(m->get(), Preset("badgr-lite"), Options(1, 4, 1e-4f, 0, 0.0));
  StatusOr<TrainReport> r = trainer.Train(src);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("color image is empty"), std::string::npos) << r.status();
}

}  // namespace
}  // namespace fedec::models
