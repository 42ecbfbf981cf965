#include "common/nn/batch_norm2d.h"

#include <cmath>

#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

void RandomAffine(BatchNorm2d* bn) {
  for (int c = 0; c < bn->weight.value.size(); ++c) {
    bn->weight.value[c] = 0.5f + 0.1f * static_cast<float>(c);
    bn->bias.value[c] = 0.2f - 0.05f * static_cast<float>(c);
  }
}

TEST(BatchNorm2d, TrainingNormalisesEachChannelAndUpdatesRunningStatistics) {
  BatchNorm2d bn("bn", 2);
  Tensor x = RandomTensor({3, 2, 4, 5}, 21, 2.0f);
  const Tensor& y = bn.Forward(x);
  for (int c = 0; c < 2; ++c) {
    double s = 0, sq = 0, xs = 0, xsq = 0;
    const int count = 3 * 20;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 20; ++j) {
        const float v = y[(i * 2 + c) * 20 + j], u = x[(i * 2 + c) * 20 + j];
        s += v; sq += v * v; xs += u; xsq += u * u;
      }
    EXPECT_NEAR(s / count, 0.0, 1e-5);
    EXPECT_NEAR(sq / count, 1.0, 1e-3);
    const double mean = xs / count, var = xsq / count - mean * mean;
    EXPECT_NEAR(bn.running_mean.value[c], 0.1 * mean, 1e-5);
    EXPECT_NEAR(bn.running_var.value[c], 0.9 + 0.1 * var * count / (count - 1), 1e-4);
  }
}

TEST(BatchNorm2d, EvaluationUsesRunningStatistics) {
  BatchNorm2d bn("bn", 1);
  bn.running_mean.value[0] = 2.0f;
  bn.running_var.value[0] = 4.0f;
  bn.set_training(false);
  Tensor x({1, 1, 1, 2});
  x[0] = 2.0f;
  x[1] = 4.0f;
  const Tensor& y = bn.Forward(x);
  EXPECT_NEAR(y[0], 0.0f, 1e-6);
  EXPECT_NEAR(y[1], 2.0f / std::sqrt(4.0f + 1e-5f), 1e-6);
}

void CheckBn(bool training, bool relu) {
  BatchNorm2d bn("bn", 3, relu);
  RandomAffine(&bn);
  bn.running_mean.value.Fill(0.1f);
  bn.running_var.value.Fill(1.5f);
  bn.set_training(training);
  Tensor x = RandomTensor({2, 3, 3, 4}, 22);
  Tensor dx;
  testing::GradCheckOptions o;
  o.eps = 1e-3f;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return bn.Forward(x); },
                           [&](const Tensor& dy) {
                             bn.weight.grad.SetZero();
                             bn.bias.grad.SetZero();
                             dx.CopyFrom(bn.Backward(dy));
                           },
                           {{"x", &x, [&] { return dx; }},
                            {"weight", &bn.weight.value, [&] { return bn.weight.grad; }},
                            {"bias", &bn.bias.value, [&] { return bn.bias.grad; }}},
                           o),
            0);
}

TEST(BatchNorm2d, TrainingGradientsMatchNumerical) { CheckBn(true, false); }
TEST(BatchNorm2d, TrainingWithFusedReluGradientsMatchNumerical) { CheckBn(true, true); }
TEST(BatchNorm2d, EvaluationGradientsMatchNumerical) { CheckBn(false, false); }

}  // namespace
}  // namespace fedec::nn
