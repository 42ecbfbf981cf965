#include "common/models/wayfast.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/nn/losses.h"
#include "fmt/format.h"

namespace fedec::models {
// A named namespace, not an anonymous one: WayFast::Encoder (declared in the header) has
// fields of these types, which GCC rejects (-Wsubobject-linkage) when this file is
// compiled inside a unity batch and so is not the main file.
namespace wayfast_internal {

int Ch(int c, float w) { return std::max(1, static_cast<int>(std::lround(c * w))); }

// One RGB level: [maxpool] + two BasicBlocks ("<p>.<first>", "<p>.<first + 1>").
struct RgbLevel {
  RgbLevel(const std::string& p, int cin, int cout, int stride, bool pool)
      : a(p + (pool ? ".1" : ".0"), cin, cout, stride), b(p + (pool ? ".2" : ".1"), cout, cout, 1) {
    if (pool) maxpool = std::make_unique<nn::MaxPool2d>(3, 2, 1);
  }
  const Tensor& Forward(const Tensor& x) {
    return b.Forward(a.Forward(maxpool ? maxpool->Forward(x) : x));
  }
  const Tensor& Backward(const Tensor& dy) {
    const Tensor& d = a.Backward(b.Backward(dy));
    return maxpool ? maxpool->Backward(d) : d;
  }
  std::unique_ptr<nn::MaxPool2d> maxpool;
  BasicBlock a, b;
};

// One depth level: conv 3x3/2 + BN + ReLU, conv 3x3/1 + BN + ReLU ("<p>.0/1", "<p>.3/4").
struct DepthLevel {
  DepthLevel(const std::string& p, int cin, int cout)
      : a(p, 0, cin, cout, 3, 2, 1, true), b(p, 3, cout, cout, 3, 1, 1, true) {}
  const Tensor& Forward(const Tensor& x) { return b.Forward(a.Forward(x)); }
  const Tensor& Backward(const Tensor& dy) { return a.Backward(b.Backward(dy)); }
  ConvBn a, b;
};

}  // namespace wayfast_internal

using wayfast_internal::Ch;
using wayfast_internal::DepthLevel;
using wayfast_internal::RgbLevel;

struct WayFast::Encoder {
  Encoder(float w)
      : r1("r1", 0, 3, Ch(64, w), 7, 2, 3, true), d1("d1", 0, 1, Ch(64, w), 7, 2, 3, true) {
    const int c[] = {Ch(64, w), Ch(64, w), Ch(128, w), Ch(256, w), Ch(512, w)};
    for (int l = 1; l < 5; ++l) {
      const std::string n = std::to_string(l + 1);
      rgb.push_back(std::make_unique<RgbLevel>("r" + n, c[l - 1], c[l], l == 1 ? 1 : 2, l == 1));
    }
    for (int l = 1; l < 5; ++l) {
      depth.push_back(std::make_unique<DepthLevel>("d" + std::to_string(l + 1), c[l - 1], c[l]));
    }
    r1.set_needs_input_grad(false);
    d1.set_needs_input_grad(false);
  }
  void CollectParameters(std::vector<Parameter*>* out) {
    r1.CollectParameters(out);
    for (auto& r : rgb) {
      r->a.CollectParameters(out);
      r->b.CollectParameters(out);
    }
    d1.CollectParameters(out);
    for (auto& d : depth) {
      d->a.CollectParameters(out);
      d->b.CollectParameters(out);
    }
  }
  void Initialize(Rng* rng) {
    r1.Initialize(rng);
    for (auto& r : rgb) {
      r->a.Initialize(rng);
      r->b.Initialize(rng);
    }
    d1.Initialize(rng);
    for (auto& d : depth) {
      d->a.Initialize(rng);
      d->b.Initialize(rng);
    }
  }
  void SetTraining(bool t) {
    r1.SetTraining(t);
    d1.SetTraining(t);
    for (auto& r : rgb) {
      r->a.SetTraining(t);
      r->b.SetTraining(t);
    }
    for (auto& d : depth) {
      d->a.SetTraining(t);
      d->b.SetTraining(t);
    }
  }
  // out[l] = rgb_l(out[l-1]) + d_l.
  void Forward(const Tensor& rgb_in, const Tensor& depth_in) {
    const Tensor* d = &d1.Forward(depth_in);
    nn::Add(r1.Forward(rgb_in), *d, &out[0]);
    for (int l = 1; l < 5; ++l) {
      d = &depth[static_cast<size_t>(l - 1)]->Forward(*d);
      nn::Add(rgb[static_cast<size_t>(l - 1)]->Forward(out[l - 1]), *d, &out[l]);
    }
  }
  // dout[l] holds the decoder's gradient for out[l]; adds the encoder's own paths:
  // out[l] feeds rgb_{l+1}, and d_l feeds both out[l] and depth_{l+1}.
  void Backward() {
    for (int l = 4; l >= 1; --l) {
      const Tensor& dr = rgb[static_cast<size_t>(l - 1)]->Backward(dout[l]);
      const Tensor* dd = &dout[l];
      if (l < 4) {
        nn::Add(dout[l], ddepth, &dsum);
        dd = &dsum;
      }
      ddepth.CopyFrom(depth[static_cast<size_t>(l - 1)]->Backward(*dd));
      nn::AddInto(dr, &dout[l - 1]);
    }
    r1.Backward(dout[0]);
    nn::Add(dout[0], ddepth, &dsum);
    d1.Backward(dsum);
  }

  ConvBn r1, d1;
  std::vector<std::unique_ptr<RgbLevel>> rgb;
  std::vector<std::unique_ptr<DepthLevel>> depth;
  Tensor out[5];
  Tensor dout[5];
  Tensor ddepth, dsum;
};

struct WayFast::Decoder {
  Decoder(float w)
      : b0("bottleneck.0", {Ch(512, w), Ch(256, w), 3, 1, 1, false}),
        b2("bottleneck.2", {Ch(256, w), Ch(256, w), 3, 1, 1, false}) {
    const int skip[] = {Ch(512, w), Ch(256, w), Ch(128, w), Ch(64, w), Ch(64, w)};
    const int mid[] = {Ch(256, w), Ch(128, w), Ch(64, w), Ch(32, w), Ch(32, w)};
    const int out[] = {Ch(128, w), Ch(64, w), Ch(32, w), Ch(32, w), 1};
    int cin = Ch(256, w);
    for (int i = 0; i < 5; ++i) {
      up.push_back(std::make_unique<UpBlock>("u" + std::to_string(i + 1), cin + skip[i], mid[i],
                                             out[i], i == 4));
      cin = out[i];
    }
  }
  void CollectParameters(std::vector<Parameter*>* out) {
    b0.CollectParameters(out);
    b2.CollectParameters(out);
    for (auto& u : up) u->CollectParameters(out);
  }
  void Initialize(Rng* rng) {
    b0.Initialize(rng);
    b2.Initialize(rng);
    for (auto& u : up) u->Initialize(rng);
  }
  // skips[0..4] = out5, out4, ..., out1.
  const Tensor& Forward(const Tensor* const skips[5]) {
    const Tensor& b = relu2.Forward(b2.Forward(relu0.Forward(b0.Forward(*skips[0]))));
    nn::ConcatChannels(b, *skips[0], &cat[0]);
    const Tensor* x = &up[0]->Forward(cat[0]);
    for (int i = 1; i < 5; ++i) {
      const Tensor& s = *skips[i];
      pads[i] = nn::FitPadding(x->dim(2), x->dim(3), s.dim(2), s.dim(3));
      fit_hw[i][0] = x->dim(2);
      fit_hw[i][1] = x->dim(3);
      nn::PadCrop2d(*x, pads[i], &fitted[i]);
      nn::ConcatChannels(fitted[i], s, &cat[i]);
      x = &up[static_cast<size_t>(i)]->Forward(cat[i]);
    }
    return *x;
  }
  // Writes the gradients of the skips into dskips[0..4] (same order as Forward).
  void Backward(const Tensor& dy, Tensor* const dskips[5]) {
    const Tensor* d = &dy;
    for (int i = 4; i >= 1; --i) {
      const Tensor& dcat = up[static_cast<size_t>(i)]->Backward(*d);
      nn::ConcatChannelsBackward(dcat, fitted[i].dim(1), &dfitted, dskips[i]);
      nn::PadCrop2dBackward(dfitted, pads[i], fit_hw[i][0], fit_hw[i][1], &dx);
      d = &dx;
    }
    const Tensor& dcat0 = up[0]->Backward(*d);
    nn::ConcatChannelsBackward(dcat0, b2.options().out_channels, &dbottleneck, dskips[0]);
    const Tensor& dskip_b = b0.Backward(relu0.Backward(b2.Backward(relu2.Backward(dbottleneck))));
    nn::AddInto(dskip_b, dskips[0]);
  }

  nn::Conv2d b0, b2;
  nn::ReLU relu0, relu2;
  std::vector<std::unique_ptr<UpBlock>> up;
  Tensor cat[5], fitted[5];
  nn::Pad2d pads[5];
  int fit_hw[5][2] = {};
  Tensor dfitted, dx, dbottleneck;
};

WayFast::WayFast(std::string preset, float width, int height, int width_px, uint64_t seed)
    : preset_(std::move(preset)),
      height_(height),
      width_(width_px),
      enc_(std::make_unique<Encoder>(width)),
      dec_(std::make_unique<Decoder>(width)) {
  enc_->CollectParameters(&tensors_);
  dec_->CollectParameters(&tensors_);
  Rng rng(seed);
  enc_->Initialize(&rng);
  dec_->Initialize(&rng);
}

WayFast::~WayFast() = default;

const Tensor& WayFast::Forward(const Batch& batch) {
  const Tensor& rgb = batch.image;
  CHECK(rgb.rank() == 4 && rgb.dim(1) == 3) << preset_ << " rgb " << nn::ShapeString(rgb.shape());
  CHECK(batch.depth.rank() == 4 && batch.depth.dim(1) == 1 && batch.depth.dim(0) == rgb.dim(0) &&
        batch.depth.dim(2) == rgb.dim(2) && batch.depth.dim(3) == rgb.dim(3))
      << preset_ << " depth " << nn::ShapeString(batch.depth.shape());
  enc_->Forward(rgb, batch.depth);
  const Tensor* skips[5] = {&enc_->out[4], &enc_->out[3], &enc_->out[2], &enc_->out[1],
                            &enc_->out[0]};
  const Tensor& y = dec_->Forward(skips);
  out_hw_in_[0] = y.dim(2);
  out_hw_in_[1] = y.dim(3);
  nn::ResizeNearest(y, rgb.dim(2), rgb.dim(3), &output_);
  return output_;
}

float WayFast::Loss(const Batch& batch, const Tensor& output, Tensor* grad) const {
  return nn::WayfastLoss(output, batch.label, batch.mask, bin_weights_, grad);
}

std::vector<float> WayFast::LossWeights() const {
  return {bin_weights_.begin(), bin_weights_.end()};
}

Status WayFast::SetLossWeights(const std::vector<float>& weights) {
  if (weights.size() != bin_weights_.size()) {
    return InvalidArgumentError(fmt::format("{}: {} loss weights, expected one per mu bin ({})",
                                            preset_, weights.size(), bin_weights_.size()));
  }
  for (size_t b = 0; b < weights.size(); ++b) {
    if (!std::isfinite(weights[b]) || weights[b] < 0) {
      return InvalidArgumentError(
          fmt::format("{}: loss weight of mu bin {} is {}", preset_, b, weights[b]));
    }
  }
  std::copy(weights.begin(), weights.end(), bin_weights_.begin());
  return OkStatus();
}

void WayFast::Backward(const Tensor& grad_output) {
  nn::ResizeNearestBackward(grad_output, out_hw_in_[0], out_hw_in_[1], &dresize_);
  Tensor* dskips[5] = {&enc_->dout[4], &enc_->dout[3], &enc_->dout[2], &enc_->dout[1],
                       &enc_->dout[0]};
  dec_->Backward(dresize_, dskips);
  enc_->Backward();
}

void WayFast::SetTraining(bool training) {
  enc_->SetTraining(training);
  for (auto& u : dec_->up) u->SetTraining(training);
}

}  // namespace fedec::models
