#include "common/nn/optimizer.h"

#include <cmath>

#include "common/nn/linear.h"
#include "common/nn/losses.h"
#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

TEST(Adam, FirstStepsMatchTorchFormula) {
  Parameter p;
  p.value = Tensor({2});
  p.grad = Tensor({2});
  p.value[0] = 1.0f;
  p.value[1] = -2.0f;
  Adam adam({&p}, {.lr = 0.1f, .weight_decay = 0.01f});
  double m0 = 0, v0 = 0, x0 = 1.0;
  for (int t = 1; t <= 3; ++t) {
    p.grad[0] = 0.5f * static_cast<float>(t);
    p.grad[1] = -0.25f;
    adam.Step();
    const double g = 0.5 * t + 0.01 * x0;
    m0 = 0.9 * m0 + 0.1 * g;
    v0 = 0.999 * v0 + 0.001 * g * g;
    x0 -= 0.1 / (1 - std::pow(0.9, t)) * m0 /
          (std::sqrt(v0) / std::sqrt(1 - std::pow(0.999, t)) + 1e-8);
    EXPECT_NEAR(p.value[0], x0, 1e-5) << "step " << t;
  }
}

TEST(Sgd, MomentumStepsMatchTorchFormula) {
  Parameter p;
  p.value = Tensor({1});
  p.grad = Tensor({1});
  p.value[0] = 1.0f;
  Sgd sgd({&p}, {.lr = 0.1f, .momentum = 0.9f, .weight_decay = 0.0f});
  p.grad[0] = 1.0f;
  sgd.Step();  // buf = 1
  EXPECT_NEAR(p.value[0], 0.9f, 1e-6);
  sgd.Step();  // buf = 1.9
  EXPECT_NEAR(p.value[0], 0.71f, 1e-6);
}

TEST(Optimizers, SkipStatisticsThatAreNotParameters) {
  Parameter stat;
  stat.value = Tensor({1});
  stat.grad = Tensor({1});
  stat.is_parameter = false;
  stat.grad[0] = 1.0f;
  Adam adam({&stat}, {});
  adam.Step();
  EXPECT_EQ(stat.value[0], 0.0f);
}

// Fits y = 2 x0 - x1 + 0.5 with a Linear layer.
template <typename Optimizer, typename Options>
float FitLine(const Options& options, int steps) {
  Linear fc("fc", 2, 1);
  Rng rng(71);
  fc.Initialize(&rng);
  Tensor x = testing::RandomTensor({16, 2}, 72), y({16, 1}), mask({16, 1}), grad;
  mask.Fill(1.0f);
  for (int i = 0; i < 16; ++i) y[i] = 2 * x[2 * i] - x[2 * i + 1] + 0.5f;
  std::vector<Parameter*> params;
  fc.CollectParameters(&params);
  Optimizer opt(params, options);
  float loss = 0;
  for (int s = 0; s < steps; ++s) {
    ZeroGrad(params);
    loss = MaskedMseLoss(fc.Forward(x), y, mask, &grad);
    fc.Backward(grad);
    opt.Step();
  }
  return loss;
}

TEST(Optimizers, AFewStepsReduceTheLossOnATinyProblem) {
  const float adam_start = FitLine<Adam>(AdamOptions{.lr = 0.05f}, 1);
  const float adam_end = FitLine<Adam>(AdamOptions{.lr = 0.05f}, 60);
  EXPECT_LT(adam_end, 0.2f * adam_start);
  const float sgd_start = FitLine<Sgd>(SgdOptions{.lr = 0.05f, .momentum = 0.9f}, 1);
  const float sgd_end = FitLine<Sgd>(SgdOptions{.lr = 0.05f, .momentum = 0.9f}, 60);
  EXPECT_LT(sgd_end, 0.2f * sgd_start);
}

}  // namespace
}  // namespace fedec::nn
