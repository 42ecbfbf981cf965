#include "common/nn/activations.h"

#include <cmath>

#include "common/nn/max_pool2d.h"
#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

// Values at least 0.05 away from ReLU's kink, so +-eps never crosses it.
Tensor AwayFromZero(const Shape& shape, uint64_t seed) {
  Tensor t = RandomTensor(shape, seed);
  for (int64_t i = 0; i < t.size(); ++i) t[i] += t[i] >= 0 ? 0.05f : -0.05f;
  return t;
}

TEST(ReLU, GradientsMatchNumerical) {
  ReLU relu;
  Tensor x = AwayFromZero({2, 3, 4}, 31);
  Tensor dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return relu.Forward(x); },
                           [&](const Tensor& dy) { dx.CopyFrom(relu.Backward(dy)); },
                           {{"x", &x, [&] { return dx; }}}),
            0);
}

TEST(Sigmoid, ForwardAndGradientsMatchNumerical) {
  Sigmoid sig;
  Tensor x = RandomTensor({2, 5}, 32, 3.0f);
  const Tensor& y = sig.Forward(x);
  EXPECT_NEAR(y[0], 1.0 / (1.0 + std::exp(-x[0])), 1e-6);
  Tensor dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return sig.Forward(x); },
                           [&](const Tensor& dy) { dx.CopyFrom(sig.Backward(dy)); },
                           {{"x", &x, [&] { return dx; }}}),
            0);
}

TEST(MaxPool2d, PicksWindowMaximaWithPadding) {
  MaxPool2d pool(3, 2, 1);
  Tensor x({1, 1, 4, 4});
  for (int i = 0; i < 16; ++i) x[i] = static_cast<float>(i);
  const Tensor& y = pool.Forward(x);
  ASSERT_EQ(y.shape(), (Shape{1, 1, 2, 2}));
  EXPECT_EQ(y[0], 5.0f);
  EXPECT_EQ(y[1], 7.0f);
  EXPECT_EQ(y[2], 13.0f);
  EXPECT_EQ(y[3], 15.0f);
}

TEST(MaxPool2d, GradientsMatchNumerical) {
  MaxPool2d pool(3, 2, 1);
  // Distinct values 0.1 apart: a perturbation of 1e-2 never changes the argmax.
  Tensor x({2, 2, 5, 6});
  for (int64_t i = 0; i < x.size(); ++i) x[i] = 0.1f * static_cast<float>((i * 37) % x.size());
  Tensor dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return pool.Forward(x); },
                           [&](const Tensor& dy) { dx.CopyFrom(pool.Backward(dy)); },
                           {{"x", &x, [&] { return dx; }}}),
            0);
}

}  // namespace
}  // namespace fedec::nn
