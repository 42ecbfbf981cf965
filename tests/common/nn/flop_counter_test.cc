#include "common/nn/flop_counter.h"

#include <gtest/gtest.h>

#include "common/nn/conv2d.h"
#include "common/nn/linear.h"

namespace fedec::nn {
namespace {

TEST(FlopCounter, LinearCountsItsProductsForwardAndBackward) {
  Linear fc("fc", /*in_features=*/5, /*out_features=*/4);
  Tensor x({3, 5});
  x.Fill(0.5f);
  ResetFlopCounter();
  const Tensor& y = fc.Forward(x);
  EXPECT_EQ(FlopsCounted(), 2 * 3 * 4 * 5);
  Tensor dy(y.shape());
  dy.Fill(1.0f);
  fc.Backward(dy);  // dW and dX: two more products of the same size.
  EXPECT_EQ(FlopsCounted(), 3 * (2 * 3 * 4 * 5));
  fc.set_needs_input_grad(false);
  ResetFlopCounter();
  fc.Forward(x);
  fc.Backward(dy);
  EXPECT_EQ(FlopsCounted(), 2 * (2 * 3 * 4 * 5));
}

TEST(FlopCounter, Conv2dCountsOutputPixelsTimesKernelTimesChannels) {
  // 2 images of 3 x 8 x 8, 4 filters of 3 x 3, stride 1, padding 1: 8 x 8 outputs.
  Conv2d conv("conv", {3, 4, 3, 1, 1, true});
  Tensor x({2, 3, 8, 8});
  x.Fill(0.25f);
  ResetFlopCounter();
  const Tensor& y = conv.Forward(x);
  const int64_t forward = 2 * (2 * int64_t{8 * 8} * 4 * (3 * 3 * 3));
  EXPECT_EQ(FlopsCounted(), forward);
  Tensor dy(y.shape());
  dy.Fill(1.0f);
  conv.Backward(dy);
  EXPECT_EQ(FlopsCounted(), 3 * forward);
}

}  // namespace
}  // namespace fedec::nn
