#include "common/nn/conv2d.h"

#include "common/nn/parallel.h"
#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

// Direct 7-loop convolution, the reference.
Tensor NaiveConv(const Tensor& x, const Conv2d& conv) {
  const Conv2dOptions& o = conv.options();
  const int n = x.dim(0), h = x.dim(2), w = x.dim(3);
  const int ho = (h + 2 * o.padding - o.kernel) / o.stride + 1;
  const int wo = (w + 2 * o.padding - o.kernel) / o.stride + 1;
  Tensor y({n, o.out_channels, ho, wo});
  for (int i = 0; i < n; ++i)
    for (int co = 0; co < o.out_channels; ++co)
      for (int oh = 0; oh < ho; ++oh)
        for (int ow = 0; ow < wo; ++ow) {
          double s = o.bias ? conv.bias.value[co] : 0.0;
          for (int ci = 0; ci < o.in_channels; ++ci)
            for (int kh = 0; kh < o.kernel; ++kh)
              for (int kw = 0; kw < o.kernel; ++kw) {
                const int ih = oh * o.stride - o.padding + kh;
                const int iw = ow * o.stride - o.padding + kw;
                if (ih < 0 || ih >= h || iw < 0 || iw >= w) continue;
                s += x[((i * o.in_channels + ci) * h + ih) * w + iw] *
                     conv.weight.value[((co * o.in_channels + ci) * o.kernel + kh) * o.kernel + kw];
              }
          y[((i * o.out_channels + co) * ho + oh) * wo + ow] = static_cast<float>(s);
        }
  return y;
}

struct ConvCase {
  const char* name;
  Conv2dOptions options;
  int h, w;
};

class Conv2dTest : public ::testing::TestWithParam<ConvCase> {};

TEST_P(Conv2dTest, ForwardMatchesDirectConvolution) {
  const ConvCase& c = GetParam();
  Conv2d conv("conv", c.options);
  Rng rng(1);
  conv.Initialize(&rng);
  Tensor x = RandomTensor({2, c.options.in_channels, c.h, c.w}, 5);
  const Tensor& y = conv.Forward(x);
  Tensor ref = NaiveConv(x, conv);
  ASSERT_EQ(y.shape(), ref.shape());
  for (int64_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-4) << i;
}

TEST_P(Conv2dTest, GradientsMatchNumerical) {
  const ConvCase& c = GetParam();
  Conv2d conv("conv", c.options);
  Rng rng(2);
  conv.Initialize(&rng);
  Tensor x = RandomTensor({2, c.options.in_channels, c.h, c.w}, 6);
  Tensor dx;
  std::vector<testing::GradTarget> targets = {{"x", &x, [&] { return dx; }},
             {"weight", &conv.weight.value, [&] { return conv.weight.grad; }}};
  if (c.options.bias) targets.push_back({"bias", &conv.bias.value, [&] { return conv.bias.grad; }});
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return conv.Forward(x); },
                           [&](const Tensor& dy) {
                             conv.weight.grad.SetZero();
                             if (c.options.bias) conv.bias.grad.SetZero();
                             dx.CopyFrom(conv.Backward(dy));
                           },
                           targets),
            0);
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, Conv2dTest,
    ::testing::Values(ConvCase{"k3s1p1", {3, 4, 3, 1, 1, false}, 6, 7},
                      ConvCase{"k7s2p3", {2, 3, 7, 2, 3, false}, 9, 10},
                      ConvCase{"k1s2", {3, 5, 1, 2, 0, false}, 6, 6},
                      ConvCase{"k1s1direct", {4, 3, 1, 1, 0, true}, 5, 4},
                      ConvCase{"k5s2valid_bias", {2, 3, 5, 2, 0, true}, 9, 11},
                      ConvCase{"k3s2p1_bias", {3, 2, 3, 2, 1, true}, 7, 8}),
    [](const ::testing::TestParamInfo<ConvCase>& info) { return std::string(info.param.name); });

TEST(Conv2d, TwoThreadsGiveTheSameOutputAsOne) {
  Conv2d conv("conv", {3, 4, 3, 1, 1, true});
  Rng rng(3);
  conv.Initialize(&rng);
  Tensor x = RandomTensor({4, 3, 8, 8}, 9);
  SetNumThreads(1);
  Tensor y1;
  y1.CopyFrom(conv.Forward(x));
  Tensor g1;
  conv.weight.grad.SetZero();
  conv.Backward(y1);
  g1.CopyFrom(conv.weight.grad);
  SetNumThreads(2);
  const Tensor& y2 = conv.Forward(x);
  // Exact on every CPU: the forward pass splits the batch between threads, and each
  // sample runs the same object code on the same data in the same order either way.
  for (int64_t i = 0; i < y1.size(); ++i) ASSERT_EQ(y1[i], y2[i]);
  conv.weight.grad.SetZero();
  conv.Backward(y1);
  for (int64_t i = 0; i < g1.size(); ++i) ASSERT_NEAR(g1[i], conv.weight.grad[i], 1e-4);
  SetNumThreads(1);
}

}  // namespace
}  // namespace fedec::nn
