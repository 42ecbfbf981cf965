#include "common/nn/shape_ops.h"

#include "gtest/gtest.h"
#include "tests/common/nn/gradient_check.h"

namespace fedec::nn {
namespace {

using testing::CheckGradients;
using testing::RandomTensor;

TEST(FitPadding, CropsOneRowAndColumnAtTopLeftLikePythonFloorDivision) {
  // wayfast at 240x424: the upsampled 16x28 against the 15x27 skip.
  const Pad2d p = FitPadding(16, 28, 15, 27);
  EXPECT_EQ(p.left, -1);
  EXPECT_EQ(p.right, 0);
  EXPECT_EQ(p.top, -1);
  EXPECT_EQ(p.bottom, 0);
  const Pad2d q = FitPadding(4, 4, 7, 6);
  EXPECT_EQ(q.top, 1);
  EXPECT_EQ(q.bottom, 2);
  EXPECT_EQ(q.left, 1);
  EXPECT_EQ(q.right, 1);
}

TEST(PadCrop2d, CropDropsTheFirstRowAndColumn) {
  Tensor x({1, 1, 2, 3});
  for (int i = 0; i < 6; ++i) x[i] = static_cast<float>(i);
  Tensor y;
  PadCrop2d(x, FitPadding(2, 3, 1, 2), &y);
  ASSERT_EQ(y.shape(), (Shape{1, 1, 1, 2}));
  EXPECT_EQ(y[0], 4.0f);
  EXPECT_EQ(y[1], 5.0f);
}

TEST(PadCrop2d, GradientsMatchNumericalForPadAndCrop) {
  for (const Pad2d pad : {Pad2d{1, 2, 0, 1}, Pad2d{-1, 0, -1, 1}}) {
    Tensor x = RandomTensor({2, 2, 3, 4}, 41);
    Tensor y, dx;
    EXPECT_EQ(CheckGradients([&]() -> const Tensor& { PadCrop2d(x, pad, &y); return y; },
                             [&](const Tensor& dy) { PadCrop2dBackward(dy, pad, 3, 4, &dx); },
                             {{"x", &x, [&] { return dx; }}}),
              0);
  }
}

TEST(ConcatChannels, GradientsMatchNumerical) {
  Tensor a = RandomTensor({2, 2, 3, 3}, 42), b = RandomTensor({2, 3, 3, 3}, 43);
  Tensor y, da, db;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { ConcatChannels(a, b, &y); return y; },
                           [&](const Tensor& dy) { ConcatChannelsBackward(dy, 2, &da, &db); },
                           {{"a", &a, [&] { return da; }}, {"b", &b, [&] { return db; }}}),
            0);
  // Exact on every CPU: concatenation copies b's values into y.
  EXPECT_EQ(y[9 * 2], b[0]);
}

TEST(ResizeNearest, MatchesTorchIndexingAndGradients) {
  Tensor x({1, 1, 2, 3});
  for (int i = 0; i < 6; ++i) x[i] = static_cast<float>(i);
  Tensor y;
  ResizeNearest(x, 4, 5, &y);
  // torch: rows floor(r * 2/4) = 0,0,1,1; cols floor(c * 3/5) = 0,0,1,1,2.
  const float expected_row0[] = {0, 0, 1, 1, 2};
  for (int c = 0; c < 5; ++c) EXPECT_EQ(y[c], expected_row0[c]);
  EXPECT_EQ(y[3 * 5 + 4], 5.0f);
  Tensor z = RandomTensor({2, 2, 3, 4}, 44), out, dz;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { ResizeNearest(z, 5, 7, &out); return out; },
                           [&](const Tensor& dy) { ResizeNearestBackward(dy, 3, 4, &dz); },
                           {{"z", &z, [&] { return dz; }}}),
            0);
}

TEST(GlobalAvgPool, GradientsMatchNumerical) {
  Tensor x = RandomTensor({2, 3, 2, 5}, 45);
  Tensor y, dx;
  EXPECT_EQ(CheckGradients([&]() -> const Tensor& { GlobalAvgPool(x, &y); return y; },
                           [&](const Tensor& dy) { GlobalAvgPoolBackward(dy, 2, 5, &dx); },
                           {{"x", &x, [&] { return dx; }}}),
            0);
}

}  // namespace
}  // namespace fedec::nn
