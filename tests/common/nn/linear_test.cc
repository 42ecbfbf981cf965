#include "common/nn/linear.h"

#include "common/nn/lstm.h"
#include "common/nn/parallel.h"
#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

void CheckLinear(int n, int in, int out) {
  Linear fc("fc", in, out);
  Rng rng(51);
  fc.Initialize(&rng);
  Tensor x = RandomTensor({n, in}, 52);
  const Tensor& y = fc.Forward(x);
  double ref = fc.bias.value[1];
  for (int k = 0; k < in; ++k) ref += x[k] * fc.weight.value[in + k];
  EXPECT_NEAR(y[1], ref, 1e-4);
  Tensor dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return fc.Forward(x); },
                           [&](const Tensor& dy) {
                             fc.weight.grad.SetZero();
                             fc.bias.grad.SetZero();
                             dx.CopyFrom(fc.Backward(dy));
                           },
                           {{"x", &x, [&] { return dx; }},
                            {"weight", &fc.weight.value, [&] { return fc.weight.grad; }},
                            {"bias", &fc.bias.value, [&] { return fc.bias.grad; }}}),
            0);
}

TEST(Linear, GradientsMatchNumerical) { CheckLinear(3, 5, 4); }

TEST(Linear, ThreadedGradientsMatchNumerical) {
  SetNumThreads(2);
  CheckLinear(16, 200, 100);  // Large enough to be split over the threads.
  SetNumThreads(1);
}

TEST(Lstm, GradientsMatchNumericalForInputsStateAndWeights) {
  Lstm lstm("lstm", 3, 4);
  Rng rng(53);
  lstm.Initialize(&rng);
  Tensor x = RandomTensor({2, 5, 3}, 54);
  Tensor h0 = RandomTensor({2, 4}, 55, 0.5f), c0 = RandomTensor({2, 4}, 56, 0.5f);
  Tensor dx, dh0, dc0;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return lstm.Forward(x, h0, c0); },
                           [&](const Tensor& dy) {
                             for (Parameter* p : {&lstm.weight_ih, &lstm.weight_hh,
                                                  &lstm.bias_ih, &lstm.bias_hh}) {
                               p->grad.SetZero();
                             }
                             dx.CopyFrom(lstm.Backward(dy));
                             dh0.CopyFrom(lstm.dh0());
                             dc0.CopyFrom(lstm.dc0());
                           },
                           {{"x", &x, [&] { return dx; }},
                            {"h0", &h0, [&] { return dh0; }},
                            {"c0", &c0, [&] { return dc0; }},
                            {"weight_ih", &lstm.weight_ih.value, [&] { return lstm.weight_ih.grad; }},
                            {"weight_hh", &lstm.weight_hh.value, [&] { return lstm.weight_hh.grad; }},
                            {"bias_ih", &lstm.bias_ih.value, [&] { return lstm.bias_ih.grad; }},
                            {"bias_hh", &lstm.bias_hh.value, [&] { return lstm.bias_hh.grad; }}}),
            0);
}

}  // namespace
}  // namespace fedec::nn
