// BADGR: the collision-prediction network of MODELS.md with the PyTorch peer's tensor
// names (peer/torch_models.py, class BADGR).
//
//   image [N, 3, H, W] in [-1, 1], actions [N, T, 2] in [-1, 1]  ->  logits [N, T]
//
//   conv.0 32@5x5/2 valid + ReLU, conv.2 64@3x3/2 + ReLU, conv.4 64@3x3/2 + ReLU,
//   flatten, img.0 dense 256 + ReLU, img.2 dense 128, ReLU, state.1 dense 128 + ReLU,
//   state.3 dense 128 -> (c0, h0) = (first 64, last 64);
//   act.0 dense 16 + ReLU, act.2 dense 16 per action; lstm (64 units) over the T action
//   embeddings from (h0, c0); head.0 dense 32 + ReLU, head.2 dense 1 per step.
//
// Forward also takes one image for N > 1 action sequences (image [1, 3, H, W], actions
// [N, T, 2]): the image features are computed once and shared, as a planner scoring
// many candidates on one frame needs; Backward then refuses (CHECK).
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_MODELS_BADGR_H_
#define FEDEC_COMMON_MODELS_BADGR_H_

#include <string>

#include "common/models/model.h"
#include "common/nn/activations.h"
#include "common/nn/conv2d.h"
#include "common/nn/linear.h"
#include "common/nn/lstm.h"

namespace fedec::models {

class Badgr : public Model {
 public:
  static constexpr int kHidden = 64;

  Badgr(std::string preset, int height, int width, int horizon, uint64_t seed);

  std::string preset() const override { return preset_; }
  const Tensor& Forward(const Batch& batch) override;
  float Loss(const Batch& batch, const Tensor& output, Tensor* grad) const override;
  void Backward(const Tensor& grad_output) override;
  void SetTraining(bool) override {}  // No batch norm.

  int height() const { return height_; }
  int width() const { return width_; }
  int horizon() const { return horizon_; }

 private:
  static int FlatFeatures(int height, int width);

  std::string preset_;
  int height_, width_, horizon_;
  nn::Conv2d conv0_, conv2_, conv4_;
  nn::ReLU relu0_, relu2_, relu4_;
  nn::Linear img0_, img2_, state1_, state3_;
  nn::ReLU relu_img0_, relu_state0_, relu_state1_;
  nn::Linear act0_, act2_;
  nn::ReLU relu_act0_;
  nn::Lstm lstm_;
  nn::Linear head0_, head2_;
  nn::ReLU relu_head0_;
  Tensor flat_, c0_, h0_, act_in_, emb_, y_flat_, logits_;
  Tensor dstate_, dlogits_, dflat_;
  bool broadcast_ = false;  // The last Forward shared one image.
};

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_BADGR_H_
