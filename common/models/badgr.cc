#include "common/models/badgr.h"

#include <algorithm>

#include "common/base/check.h"
#include "common/nn/losses.h"

namespace fedec::models {

int Badgr::FlatFeatures(int height, int width) {
  auto out = [](int n, int k) { return (n - k) / 2 + 1; };
  return 64 * out(out(out(height, 5), 3), 3) * out(out(out(width, 5), 3), 3);
}

Badgr::Badgr(std::string preset, int height, int width, int horizon, uint64_t seed)
    : preset_(std::move(preset)),
      height_(height),
      width_(width),
      horizon_(horizon),
      conv0_("conv.0", {3, 32, 5, 2, 0, true}),
      conv2_("conv.2", {32, 64, 3, 2, 0, true}),
      conv4_("conv.4", {64, 64, 3, 2, 0, true}),
      img0_("img.0", FlatFeatures(height, width), 256),
      img2_("img.2", 256, 128),
      state1_("state.1", 128, 128),
      state3_("state.3", 128, 2 * kHidden),
      act0_("act.0", 2, 16),
      act2_("act.2", 16, 16),
      lstm_("lstm", 16, kHidden),
      head0_("head.0", kHidden, 32),
      head2_("head.2", 32, 1) {
  CHECK_GT(FlatFeatures(height, width), 0) << preset_ << " input " << height << "x" << width;
  conv0_.set_needs_input_grad(false);
  act0_.set_needs_input_grad(false);
  for (nn::Conv2d* c : {&conv0_, &conv2_, &conv4_}) c->CollectParameters(&tensors_);
  for (nn::Linear* l : {&img0_, &img2_, &state1_, &state3_, &act0_, &act2_}) {
    l->CollectParameters(&tensors_);
  }
  lstm_.CollectParameters(&tensors_);
  head0_.CollectParameters(&tensors_);
  head2_.CollectParameters(&tensors_);
  nn::Rng rng(seed);
  for (nn::Conv2d* c : {&conv0_, &conv2_, &conv4_}) c->Initialize(&rng);
  for (nn::Linear* l : {&img0_, &img2_, &state1_, &state3_, &act0_, &act2_}) l->Initialize(&rng);
  lstm_.Initialize(&rng);
  head0_.Initialize(&rng);
  head2_.Initialize(&rng);
}

const Tensor& Badgr::Forward(const Batch& batch) {
  const Tensor& img = batch.image;
  CHECK(img.rank() == 4 && img.dim(1) == 3 && img.dim(2) == height_ && img.dim(3) == width_)
      << preset_ << " image " << nn::ShapeString(img.shape());
  const int images = img.dim(0);
  const int n = batch.actions.rank() == 3 ? batch.actions.dim(0) : -1;
  CHECK(images == n || (images == 1 && n > 1))
      << preset_ << " " << images << " images for " << n << " action sequences";
  broadcast_ = images != n;
  CHECK(batch.actions.rank() == 3 &&
        batch.actions.dim(1) == horizon_ && batch.actions.dim(2) == 2)
      << preset_ << " actions " << nn::ShapeString(batch.actions.shape());
  const Tensor& f = relu4_.Forward(conv4_.Forward(
      relu2_.Forward(conv2_.Forward(relu0_.Forward(conv0_.Forward(img))))));
  flat_.CopyFrom(f);
  flat_.Reshape({images, static_cast<int>(f.size() / images)});
  const Tensor& s = state3_.Forward(relu_state1_.Forward(state1_.Forward(
      relu_state0_.Forward(img2_.Forward(relu_img0_.Forward(img0_.Forward(flat_)))))));
  c0_.Resize({n, kHidden});
  h0_.Resize({n, kHidden});
  for (int i = 0; i < n; ++i) {
    const float* row = s.data() + (broadcast_ ? 0 : i) * 2 * kHidden;
    std::copy(row, row + kHidden, c0_.data() + i * kHidden);
    std::copy(row + kHidden, row + 2 * kHidden, h0_.data() + i * kHidden);
  }
  act_in_.CopyFrom(batch.actions);
  act_in_.Reshape({n * horizon_, 2});
  emb_.CopyFrom(act2_.Forward(relu_act0_.Forward(act0_.Forward(act_in_))));
  emb_.Reshape({n, horizon_, 16});
  y_flat_.CopyFrom(lstm_.Forward(emb_, h0_, c0_));
  y_flat_.Reshape({n * horizon_, kHidden});
  logits_.CopyFrom(head2_.Forward(relu_head0_.Forward(head0_.Forward(y_flat_))));
  logits_.Reshape({n, horizon_});
  return logits_;
}

float Badgr::Loss(const Batch& batch, const Tensor& output, Tensor* grad) const {
  return nn::BceWithLogitsLoss(output, batch.label, batch.mask, grad);
}

void Badgr::Backward(const Tensor& grad_output) {
  CHECK(!broadcast_) << preset_ << ": Backward after a Forward of one image for many sequences";
  const int n = grad_output.dim(0);
  dlogits_.CopyFrom(grad_output);
  dlogits_.Reshape({n * horizon_, 1});
  Tensor dy;
  dy.CopyFrom(head0_.Backward(relu_head0_.Backward(head2_.Backward(dlogits_))));
  dy.Reshape({n, horizon_, kHidden});
  Tensor demb;
  demb.CopyFrom(lstm_.Backward(dy));
  demb.Reshape({n * horizon_, 16});
  act0_.Backward(relu_act0_.Backward(act2_.Backward(demb)));
  dstate_.Resize({n, 2 * kHidden});
  for (int i = 0; i < n; ++i) {
    std::copy(lstm_.dc0().data() + i * kHidden, lstm_.dc0().data() + (i + 1) * kHidden,
              dstate_.data() + i * 2 * kHidden);
    std::copy(lstm_.dh0().data() + i * kHidden, lstm_.dh0().data() + (i + 1) * kHidden,
              dstate_.data() + i * 2 * kHidden + kHidden);
  }
  const Tensor& dflat = img0_.Backward(relu_img0_.Backward(img2_.Backward(relu_state0_.Backward(
      state1_.Backward(relu_state1_.Backward(state3_.Backward(dstate_)))))));
  dflat_.CopyFrom(dflat);
  dflat_.Reshape(relu4_.output().shape());
  conv0_.Backward(relu0_.Backward(conv2_.Backward(relu2_.Backward(conv4_.Backward(relu4_.Backward(dflat_))))));
}

}  // namespace fedec::models
