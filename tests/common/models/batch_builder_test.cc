#include "common/models/batch_builder.h"

#include <algorithm>
#include <cmath>

#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"
#include "tests/common/models/memory_source.h"

namespace fedec::models {
namespace {

PresetInfo Preset(const char* name) {
  StatusOr<PresetInfo> p = FindPreset(name);
  CHECK_OK(p.status());
  return *p;
}

TEST(BatchBuilder, WayfastNormalisesColourDepthAndLabelsAsMODELSmd) {
  data::Sample s = testing::WayfastSample(96, 128, true);
  s.color.at<cv::Vec3b>(0, 0) = cv::Vec3b(10, 20, 30);  // B, G, R.
  s.depth.at<uint16_t>(0, 0) = 3523;
  BatchBuilder b(Preset("wayfast-lite"));
  Batch batch;
  ASSERT_TRUE(b.Build({s}, nullptr, &batch).ok());
  ASSERT_EQ(batch.image.shape(), (nn::Shape{1, 3, 96, 128}));
  const long hw = 96 * 128;
  EXPECT_NEAR(batch.image[0], (30 / 255.0 - 0.485) / 0.229, 1e-5);       // R plane.
  EXPECT_NEAR(batch.image[hw], (20 / 255.0 - 0.456) / 0.224, 1e-5);      // G plane.
  EXPECT_NEAR(batch.image[2 * hw], (10 / 255.0 - 0.406) / 0.225, 1e-5);  // B plane.
  EXPECT_NEAR(batch.depth[0], (3.523 - 3.5235) / 10.6645, 1e-6);
  const long bottom_right = 95 * 128 + 127, bottom_left = 95 * 128;
  EXPECT_EQ(batch.mask[0], 0.0f);
  EXPECT_EQ(batch.mask[bottom_right], 1.0f);
  EXPECT_NEAR(batch.label[bottom_right], 200 / 255.0, 1e-6);
  EXPECT_NEAR(batch.label[bottom_left], 50 / 255.0, 1e-6);
}

TEST(BatchBuilder, ResizesSamplesOfAnotherSizeToThePresets) {
  BatchBuilder b(Preset("wayfast-lite"));
  Batch batch;
  ASSERT_TRUE(b.Build({testing::WayfastSample(48, 64, true)}, nullptr, &batch).ok());
  EXPECT_EQ(batch.depth.shape(), (nn::Shape{1, 1, 96, 128}));
  EXPECT_EQ(batch.mask[95 * 128 + 127], 1.0f);
}

TEST(BatchBuilder, FlipMirrorsColourAndLabelsTogether) {
  BatchBuilder b(Preset("wayfast-lite"), {.color_jitter = 0.0f, .flip_probability = 1.0f});
  Batch plain, flipped;
  const data::Sample s = testing::WayfastSample(96, 128, true);
  ASSERT_TRUE(BatchBuilder(Preset("wayfast-lite")).Build({s}, nullptr, &plain).ok());
  nn::Rng rng(1);
  ASSERT_TRUE(b.Build({s}, &rng, &flipped).ok());
  for (int r : {0, 60, 95}) {
    for (int c : {0, 10, 127}) {
      const long j = r * 128 + c, m = r * 128 + (127 - c);
      // Exact on every CPU: the flip only moves pixels; one per-pixel map makes each (all three).
      EXPECT_EQ(flipped.image[j], plain.image[m]);
      EXPECT_EQ(flipped.label[j], plain.label[m]);
      EXPECT_EQ(flipped.mask[j], plain.mask[m]);
    }
  }
}

// Brightness, contrast, saturation and hue all map a grey pixel to a grey pixel, so a
// jittered grey image must stay grey in every channel: a scalar that reached only the
// first channel (OpenCV's Mat + double on a 3-channel matrix) would tint it.
TEST(BatchBuilder, ColorJitterKeepsAGreyImageGrey) {
  data::Sample s = testing::WayfastSample(96, 128, true);
  for (int r = 0; r < s.color.rows; ++r) {
    for (int c = 0; c < s.color.cols; ++c) {
      const uint8_t v = static_cast<uint8_t>((r * 7 + c * 3) % 256);
      s.color.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
    }
  }
  BatchBuilder b(Preset("wayfast-lite"), {.color_jitter = 0.3f, .flip_probability = 0.0f});
  const long hw = 96 * 128;
  for (uint64_t seed : {1, 2, 3, 4}) {
    nn::Rng rng(seed);
    Batch batch;
    ASSERT_TRUE(b.Build({s}, &rng, &batch).ok());
    double max_spread = 0;
    for (long i = 0; i < hw; ++i) {
      // Undo the per-channel normalisation of MODELS.md to compare values in [0, 1].
      const double red = batch.image[i] * 0.229 + 0.485;
      const double green = batch.image[hw + i] * 0.224 + 0.456;
      const double blue = batch.image[2 * hw + i] * 0.225 + 0.406;
      max_spread = std::max({max_spread, std::fabs(red - green), std::fabs(green - blue)});
    }
    EXPECT_LT(max_spread, 1e-3) << "seed " << seed;
  }
}

TEST(BatchBuilder, ColorJitterChangesColourWithinItsRangeButNotLabels) {
  BatchBuilder b(Preset("wayfast-lite"), {.color_jitter = 0.1f, .flip_probability = 0.0f});
  const data::Sample s = testing::WayfastSample(96, 128, true);
  Batch plain, jittered;
  ASSERT_TRUE(b.Build({s}, nullptr, &plain).ok());
  nn::Rng rng(7);
  ASSERT_TRUE(b.Build({s}, &rng, &jittered).ok());
  double max_diff = 0;
  for (int64_t i = 0; i < plain.image.size(); ++i) {
    max_diff = std::max(max_diff, static_cast<double>(std::fabs(plain.image[i] - jittered.image[i])));
  }
  EXPECT_GT(max_diff, 1e-3);
  EXPECT_LT(max_diff, 1.5);  // Normalised units: 0.1 jitter moves [0, 1] values by < 0.35.
  // Exact on every CPU: jitter touches colour only; both labels are the same byte / 255.
  for (int64_t i = 0; i < plain.label.size(); ++i) ASSERT_EQ(plain.label[i], jittered.label[i]);
}

TEST(BatchBuilder, BadgrNormalisesImageActionsAndMasksDoneSteps) {
  BatchBuilder b(Preset("badgr-lite"), {}, CollisionWeighting::kNone);
  Batch batch;
  ASSERT_TRUE(b.Build({testing::BadgrSample(48, 64, 8, false), testing::BadgrSample(48, 64, 8, true)},
                      nullptr, &batch)
                  .ok());
  EXPECT_EQ(batch.image.shape(), (nn::Shape{2, 3, 48, 64}));
  EXPECT_NEAR(batch.image[0], 30 / 255.0 * 2 - 1, 1e-6);
  EXPECT_NEAR(batch.actions[0], -1.0f, 1e-6);  // v = 0.75.
  EXPECT_NEAR(batch.actions[1], -0.5f, 1e-6);
  EXPECT_NEAR(batch.actions[2], 0.0f, 1e-6);   // v = 1.0.
  EXPECT_EQ(batch.mask[5], 1.0f);
  EXPECT_EQ(batch.mask[6], 0.0f);  // Dark episode done at step 6.
  EXPECT_EQ(batch.label[8 + 2], 0.0f);
  EXPECT_EQ(batch.label[8 + 3], 1.0f);
}

TEST(BatchBuilder, RejectsMalformedSamplesNamingThem) {
  BatchBuilder wayfast(Preset("wayfast-lite")), badgr(Preset("badgr-lite"));
  Batch batch;
  data::Sample no_depth = testing::WayfastSample(96, 128, true);
  no_depth.depth = cv::Mat();
  Status s = wayfast.Build({testing::WayfastSample(96, 128, true), no_depth}, nullptr, &batch);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("sample 1: depth"), std::string::npos) << s;
  data::Sample grey = testing::WayfastSample(96, 128, true);
  cv::cvtColor(grey.color, grey.color, cv::COLOR_BGR2GRAY);
  EXPECT_FALSE(wayfast.Build({grey}, nullptr, &batch).ok());
  Status h = badgr.Build({testing::BadgrSample(48, 64, 5, true)}, nullptr, &batch);
  EXPECT_NE(h.message().find("needs 8"), std::string::npos) << h;
}

TEST(BatchBuilder, BadgrBalancesCollisionAndFreeStepsOfTheBatch) {
  const std::vector<data::Sample> samples = {testing::BadgrSample(48, 64, 8, false),
                                             testing::BadgrSample(48, 64, 8, true)};
  Batch plain, balanced;
  ASSERT_TRUE(BatchBuilder(Preset("badgr-lite"), {}, CollisionWeighting::kNone)
                  .Build(samples, nullptr, &plain)
                  .ok());
  ASSERT_TRUE(BatchBuilder(Preset("badgr-lite")).Build(samples, nullptr, &balanced).ok());
  double kept = 0, positives = 0, positive_weight = 0, negative_weight = 0;
  for (int64_t k = 0; k < plain.mask.size(); ++k) {
    if (plain.mask[k] == 0) {
      EXPECT_EQ(balanced.mask[k], 0.0f);  // Done steps stay out.
      continue;
    }
    kept += 1;
    const bool positive = plain.label[k] > 0.5f;
    positives += positive ? 1 : 0;
    (positive ? positive_weight : negative_weight) += balanced.mask[k];
  }
  ASSERT_GT(positives, 0);
  ASSERT_LT(positives, kept);
  // Each class carries half of the kept steps' weight, and the total is unchanged.
  EXPECT_NEAR(positive_weight, kept / 2, 1e-4);
  EXPECT_NEAR(negative_weight, kept / 2, 1e-4);
}

}  // namespace
}  // namespace fedec::models
