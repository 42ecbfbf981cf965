#include "common/nn/losses.h"

#include "common/nn/random.h"

#include <array>
#include <cmath>


#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

// A prediction in (0, 1), mu on a third of the pixels (the path), 0 elsewhere.
struct WayfastBatch {
  Tensor pred, mu, path;
  WayfastBatch() : pred({2, 1, 3, 4}), mu({2, 1, 3, 4}), path({2, 1, 3, 4}) {
    for (int64_t i = 0; i < pred.size(); ++i) {
      pred[i] = 0.5f + 0.4f * HashUniform(61, static_cast<uint64_t>(i));
      path[i] = i % 3 == 0 ? 1.0f : 0.0f;
      mu[i] = path[i] * (0.5f + 0.5f * HashUniform(62, static_cast<uint64_t>(i)));
    }
  }
};

TEST(WayfastLoss, BinWeightsAreTheReferencesPointOneOverDensity) {
  Tensor mu({1, 1, 1, 5}), path({1, 1, 1, 5});
  const float m[] = {0.1f, 0.15f, 0.9f, 1.0f, 0.5f};
  for (int i = 0; i < 5; ++i) {
    mu[i] = m[i];
    path[i] = i < 4 ? 1.0f : 0.0f;  // The last pixel is off the path.
  }
  std::array<double, kWayfastBins> counts{};
  CountWayfastPathBins(mu, path, &counts);
  // Exact on every CPU: the counts are small integers, summed exactly in a double.
  EXPECT_EQ(counts[0], 2.0);
  EXPECT_EQ(counts[2], 0.0);
  EXPECT_EQ(counts[4], 2.0);  // mu = 1.0 falls in the last bin.
  // np.histogram(density=True): 2 / (4 * 0.2) = 2.5 per bin; 0.1 / 2.5 = 0.04.
  const WayfastBinWeights w = WayfastBinWeightsFromCounts(counts);
  EXPECT_NEAR(w[0], 0.04f, 1e-7);
  EXPECT_NEAR(w[4], 0.04f, 1e-7);
  // Exact: an empty bin's weight is assigned 0 and a missing histogram's 1, not computed.
  EXPECT_EQ(w[2], 0.0f);  // An empty bin: no label to weigh (the reference divides by 0).
  const WayfastBinWeights none = WayfastBinWeightsFromCounts({});
  EXPECT_EQ(none[0], 1.0f);
}

TEST(WayfastLoss, RarerBinsWeighMoreInverselyToTheirShare) {
  const WayfastBinWeights w = WayfastBinWeightsFromCounts({30, 0, 10, 0, 60});
  EXPECT_NEAR(w[0] / w[4], 2.0, 1e-6);
  EXPECT_NEAR(w[2] / w[4], 6.0, 1e-6);
}

TEST(WayfastLoss, ValueIsTheWeightedMeanOverAllPixels) {
  Tensor pred({1, 1, 1, 4}), mu({1, 1, 1, 4}), path({1, 1, 1, 4}), grad;
  pred.Fill(0.5f);
  mu[0] = 0.1f;
  path[0] = 1.0f;
  mu[1] = 0.9f;
  path[1] = 1.0f;
  const WayfastBinWeights w = {0.25f, 1, 1, 1, 0.75f};
  const float loss = WayfastLoss(pred, mu, path, w, &grad);
  EXPECT_NEAR(loss, (0.25 * 0.4 + 0.75 * 0.4) / 4.0, 1e-6);
  EXPECT_NEAR(grad[0], 0.25 / 4.0, 1e-6);
  EXPECT_NEAR(grad[1], -0.75 / 4.0, 1e-6);
  EXPECT_EQ(grad[2], 0.0f);
}

// The bug the dataset-level weights fix: under the per-batch rule a batch whose path is
// one terrain (every mu in one bin) weighed that bin 1 - 1 = 0 and had loss 0 whatever
// the prediction. With fixed weights the same batch has a loss.
TEST(WayfastLoss, ABatchOfOneTerrainStillHasALoss) {
  Tensor pred({1, 1, 1, 4}), mu({1, 1, 1, 4}), path({1, 1, 1, 4}), grad;
  pred.Fill(0.0f);
  for (int i = 0; i < 4; ++i) mu[i] = 0.9f, path[i] = 1.0f;
  const WayfastBinWeights w = WayfastBinWeightsFromCounts({50, 0, 0, 0, 50});
  EXPECT_GT(WayfastLoss(pred, mu, path, w, &grad), 0.0f);
}

TEST(WayfastLoss, GradientsMatchNumerical) {
  const WayfastBinWeights kWeights = {0.3f, 0.5f, 0.7f, 0.9f, 1.1f};
  WayfastBatch b;
  Tensor grad, out({1});
  testing::GradCheckOptions o;
  o.eps = 1e-3f;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& {
                             Tensor g;
                             out[0] = WayfastLoss(b.pred, b.mu, b.path, kWeights, &g);
                             return out;
                           },
                           [&](const Tensor& dy) {
                             WayfastLoss(b.pred, b.mu, b.path, kWeights, &grad);
                             for (int64_t i = 0; i < grad.size(); ++i) grad[i] *= dy[0];
                           },
                           {{"pred", &b.pred, [&] { return grad; }}}, o),
            0);
}

template <typename Loss>
void CheckMaskedLoss(Loss loss) {
  Tensor pred = RandomTensor({2, 8}, 63, 2.0f), target({2, 8}), mask({2, 8}), grad, out({1});
  for (int64_t i = 0; i < target.size(); ++i) {
    target[i] = (i % 4 == 0) ? 1.0f : 0.0f;
    mask[i] = (i % 8 < 6) ? 1.0f : 0.0f;
    if (std::fabs(pred[i] - target[i]) < 0.05f) pred[i] += 0.1f;  // Away from L1's kink.
  }
  testing::GradCheckOptions o;
  o.eps = 1e-3f;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& {
                             Tensor g;
                             out[0] = loss(pred, target, mask, &g);
                             return out;
                           },
                           [&](const Tensor& dy) {
                             loss(pred, target, mask, &grad);
                             for (int64_t i = 0; i < grad.size(); ++i) grad[i] *= dy[0];
                           },
                           {{"pred", &pred, [&] { return grad; }}}, o),
            0);
}

TEST(MaskedL1Loss, GradientsMatchNumerical) { CheckMaskedLoss(MaskedL1Loss); }
TEST(MaskedMseLoss, GradientsMatchNumerical) { CheckMaskedLoss(MaskedMseLoss); }
TEST(BceWithLogitsLoss, GradientsMatchNumerical) { CheckMaskedLoss(BceWithLogitsLoss); }

TEST(BceWithLogitsLoss, MaskedStepsDoNotCount) {
  Tensor x({1, 2}), y({1, 2}), mask({1, 2}), grad;
  x[0] = 0.3f;
  y[0] = 1.0f;
  x[1] = 50.0f;  // Would dominate the loss if it counted.
  mask[0] = 1.0f;
  const float loss = BceWithLogitsLoss(x, y, mask, &grad);
  EXPECT_NEAR(loss, std::log1p(std::exp(-0.3)), 1e-6);
  EXPECT_EQ(grad[1], 0.0f);
}

TEST(MaskedL1Loss, EmptyMaskGivesZero) {
  Tensor p({3}), t({3}), m({3}), g;
  p.Fill(1.0f);
  EXPECT_EQ(MaskedL1Loss(p, t, m, &g), 0.0f);
  EXPECT_EQ(g[0], 0.0f);
}

}  // namespace
}  // namespace fedec::nn
