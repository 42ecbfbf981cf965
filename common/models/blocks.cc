#include "common/models/blocks.h"

#include "common/base/check.h"
#include "common/nn/shape_ops.h"

namespace fedec::models {

ConvBn::ConvBn(const std::string& prefix, int index, int cin, int cout, int kernel,
               int stride, int padding, bool relu)
    : conv_(prefix + "." + std::to_string(index), {cin, cout, kernel, stride, padding, false}),
      bn_(prefix + "." + std::to_string(index + 1), cout, relu) {}

void ConvBn::CollectParameters(std::vector<Parameter*>* out) {
  conv_.CollectParameters(out);
  bn_.CollectParameters(out);
}

BasicBlock::BasicBlock(const std::string& prefix, int cin, int cout, int stride)
    : c1_(prefix + ".c1", {cin, cout, 3, stride, 1, false}),
      b1_(prefix + ".b1", cout, /*fused_relu=*/true),
      c2_(prefix + ".c2", {cout, cout, 3, 1, 1, false}),
      b2_(prefix + ".b2", cout) {
  if (stride != 1 || cin != cout) {
    down_conv_ = std::make_unique<nn::Conv2d>(prefix + ".down.0",
                                              nn::Conv2dOptions{cin, cout, 1, stride, 0, false});
    down_bn_ = std::make_unique<nn::BatchNorm2d>(prefix + ".down.1", cout);
  }
}

void BasicBlock::Initialize(Rng* rng) {
  c1_.Initialize(rng);
  c2_.Initialize(rng);
  if (down_conv_) down_conv_->Initialize(rng);
}

void BasicBlock::CollectParameters(std::vector<Parameter*>* out) {
  c1_.CollectParameters(out);
  b1_.CollectParameters(out);
  c2_.CollectParameters(out);
  b2_.CollectParameters(out);
  if (down_conv_) {
    down_conv_->CollectParameters(out);
    down_bn_->CollectParameters(out);
  }
}

void BasicBlock::SetTraining(bool training) {
  b1_.set_training(training);
  b2_.set_training(training);
  if (down_bn_) down_bn_->set_training(training);
}

const Tensor& BasicBlock::Forward(const Tensor& x) {
  const Tensor& main = b2_.Forward(c2_.Forward(b1_.Forward(c1_.Forward(x))));
  const Tensor& shortcut = down_conv_ ? down_bn_->Forward(down_conv_->Forward(x)) : x;
  CHECK(main.shape() == shortcut.shape());
  y_.Resize(main.shape());
  const float* __restrict a = main.data();
  const float* __restrict b = shortcut.data();
  float* __restrict y = y_.data();
  const int64_t n = y_.size();
  for (int64_t i = 0; i < n; ++i) y[i] = std::max(0.0f, a[i] + b[i]);
  return y_;
}

const Tensor& BasicBlock::Backward(const Tensor& dy) {
  dmain_.Resize(dy.shape());
  {
    const float* __restrict y = y_.data();
    const float* __restrict g = dy.data();
    float* __restrict d = dmain_.data();
    const int64_t n = dy.size();
    for (int64_t i = 0; i < n; ++i) d[i] = y[i] > 0.0f ? g[i] : 0.0f;
  }
  const Tensor& dx_main = c1_.Backward(b1_.Backward(c2_.Backward(b2_.Backward(dmain_))));
  dx_.CopyFrom(dx_main);
  const Tensor& dx_short = down_conv_ ? down_conv_->Backward(down_bn_->Backward(dmain_)) : dmain_;
  nn::AddInto(dx_short, &dx_);
  return dx_;
}

UpBlock::UpBlock(const std::string& prefix, int cin, int cmid, int cout, bool final)
    : final_(final),
      t_(prefix + ".t", {cin, cmid, 2, 2, 0, true}),
      tb_(prefix + ".tb", cmid, /*fused_relu=*/true),
      c_(prefix + ".c", {cmid, cout, 3, 1, 1, false}),
      cb_(prefix + ".cb", cout, /*fused_relu=*/!final) {}

void UpBlock::Initialize(Rng* rng) {
  t_.Initialize(rng);
  c_.Initialize(rng);
}

void UpBlock::CollectParameters(std::vector<Parameter*>* out) {
  t_.CollectParameters(out);
  tb_.CollectParameters(out);
  c_.CollectParameters(out);
  cb_.CollectParameters(out);
}

void UpBlock::SetTraining(bool training) {
  tb_.set_training(training);
  cb_.set_training(training);
}

const Tensor& UpBlock::Forward(const Tensor& x) {
  const Tensor& y = cb_.Forward(c_.Forward(tb_.Forward(t_.Forward(x))));
  return final_ ? sigmoid_.Forward(y) : y;
}

const Tensor& UpBlock::Backward(const Tensor& dy) {
  const Tensor& d = final_ ? sigmoid_.Backward(dy) : dy;
  return t_.Backward(tb_.Backward(c_.Backward(cb_.Backward(d))));
}

}  // namespace fedec::models
