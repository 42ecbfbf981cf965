#include "common/nn/conv_transpose2d.h"

#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

// Scatter form of the transposed convolution, the reference.
Tensor NaiveConvTranspose(const Tensor& x, const ConvTranspose2d& t, int cout, int k, int s,
                          int p) {
  const int n = x.dim(0), cin = x.dim(1), h = x.dim(2), w = x.dim(3);
  const int ho = (h - 1) * s - 2 * p + k, wo = (w - 1) * s - 2 * p + k;
  Tensor y({n, cout, ho, wo});
  for (int i = 0; i < n; ++i)
    for (int co = 0; co < cout; ++co)
      for (int j = 0; j < ho * wo; ++j) y[(i * cout + co) * ho * wo + j] = t.bias.value[co];
  for (int i = 0; i < n; ++i)
    for (int ci = 0; ci < cin; ++ci)
      for (int ih = 0; ih < h; ++ih)
        for (int iw = 0; iw < w; ++iw)
          for (int co = 0; co < cout; ++co)
            for (int kh = 0; kh < k; ++kh)
              for (int kw = 0; kw < k; ++kw) {
                const int oh = ih * s - p + kh, ow = iw * s - p + kw;
                if (oh < 0 || oh >= ho || ow < 0 || ow >= wo) continue;
                y[((i * cout + co) * ho + oh) * wo + ow] +=
                    x[((i * cin + ci) * h + ih) * w + iw] *
                    t.weight.value[((ci * cout + co) * k + kh) * k + kw];
              }
  return y;
}

struct Case {
  int cin, cout, k, s, p;
};

class ConvTranspose2dTest : public ::testing::TestWithParam<Case> {};

TEST_P(ConvTranspose2dTest, ForwardMatchesScatterReference) {
  const Case c = GetParam();
  ConvTranspose2d t("t", {c.cin, c.cout, c.k, c.s, c.p, true});
  Rng rng(4);
  t.Initialize(&rng);
  Tensor x = RandomTensor({2, c.cin, 4, 5}, 11);
  const Tensor& y = t.Forward(x);
  Tensor ref = NaiveConvTranspose(x, t, c.cout, c.k, c.s, c.p);
  ASSERT_EQ(y.shape(), ref.shape());
  for (int64_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-4) << i;
}

TEST_P(ConvTranspose2dTest, GradientsMatchNumerical) {
  const Case c = GetParam();
  ConvTranspose2d t("t", {c.cin, c.cout, c.k, c.s, c.p, true});
  Rng rng(5);
  t.Initialize(&rng);
  Tensor x = RandomTensor({2, c.cin, 3, 4}, 12);
  Tensor dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { return t.Forward(x); },
                           [&](const Tensor& dy) {
                             t.weight.grad.SetZero();
                             t.bias.grad.SetZero();
                             dx.CopyFrom(t.Backward(dy));
                           },
                           {{"x", &x, [&] { return dx; }},
                            {"weight", &t.weight.value, [&] { return t.weight.grad; }},
                            {"bias", &t.bias.value, [&] { return t.bias.grad; }}}),
            0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, ConvTranspose2dTest,
                         ::testing::Values(Case{3, 2, 2, 2, 0}, Case{2, 3, 3, 2, 1},
                                           Case{2, 2, 3, 1, 0}));

}  // namespace
}  // namespace fedec::nn
