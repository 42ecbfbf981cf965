#include "common/nn/losses.h"

#include "common/nn/random.h"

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

TEST(WayfastLoss, WeightsBinsByOneMinusTheirShareOfPathPixels) {
  Tensor mu({1, 1, 1, 4}), path({1, 1, 1, 4});
  const float m[] = {0.1f, 0.15f, 0.9f, 1.0f};
  for (int i = 0; i < 4; ++i) {
    mu[i] = m[i];
    path[i] = 1.0f;
  }
  const auto w = WayfastBinWeights(mu, path);
  // FLOAT_EQ holds on every CPU: each weight is 1 - (pixels in its bin) / 4, exact (all three).
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[1], 1.0f);
  EXPECT_FLOAT_EQ(w[4], 0.5f);  // mu = 1.0 falls in the last bin.
}

TEST(WayfastLoss, ValueIsTheWeightedMeanOverAllPixels) {
  Tensor pred({1, 1, 1, 4}), mu({1, 1, 1, 4}), path({1, 1, 1, 4}), grad;
  pred.Fill(0.5f);
  mu[0] = 0.1f;
  path[0] = 1.0f;
  mu[1] = 0.9f;
  path[1] = 1.0f;
  // Two bins, each with half of the path: w = 0.5 for both.
  const float loss = WayfastLoss(pred, mu, path, &grad);
  EXPECT_NEAR(loss, (0.5 * 0.4 + 0.5 * 0.4) / 4.0, 1e-6);
  EXPECT_NEAR(grad[0], 0.5 / 4.0, 1e-6);
  EXPECT_NEAR(grad[1], -0.5 / 4.0, 1e-6);
  EXPECT_EQ(grad[2], 0.0f);
}

TEST(WayfastLoss, GradientsMatchNumerical) {
  WayfastBatch b;
  Tensor grad, out({1});
  testing::GradCheckOptions o;
  o.eps = 1e-3f;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& {
                             Tensor g;
                             out[0] = WayfastLoss(b.pred, b.mu, b.path, &g);
                             return out;
                           },
                           [&](const Tensor& dy) {
                             WayfastLoss(b.pred, b.mu, b.path, &grad);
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
