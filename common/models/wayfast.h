// WayFAST: the traversability network of MODELS.md (ResNet-18 RGB trunk + depth encoder
// fused by addition at five levels, a two-conv bottleneck, a five-stage U-Net decoder
// with skip concatenation and a sigmoid output resized to the input size), with the
// PyTorch peer's tensor names (peer/torch_models.py, class WayFAST).
//
//   rgb [N, 3, H, W], depth [N, 1, H, W]  ->  traversability [N, 1, H, W] in (0, 1)
//
// Channel counts are 64/128/256/512 times `width` (rounded, at least 1); the output
// channel is always 1. Before each concatenation the upsampled tensor is padded or
// cropped to the skip's size exactly as the peer's fit() (nn::FitPadding).
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_MODELS_WAYFAST_H_
#define FEDEC_COMMON_MODELS_WAYFAST_H_

#include <memory>
#include <string>
#include <vector>

#include "common/models/blocks.h"
#include "common/models/model.h"
#include "common/nn/losses.h"
#include "common/nn/max_pool2d.h"
#include "common/nn/shape_ops.h"

namespace fedec::models {

class WayFast : public Model {
 public:
  // `preset` names the model in errors and reports; height x width is the input (and
  // output) size; weights are initialised as PyTorch's defaults from `seed`.
  WayFast(std::string preset, float width, int height, int width_px, uint64_t seed);
  ~WayFast() override;

  std::string preset() const override { return preset_; }
  const Tensor& Forward(const Batch& batch) override;
  float Loss(const Batch& batch, const Tensor& output, Tensor* grad) const override;
  void Backward(const Tensor& grad_output) override;
  void SetTraining(bool training) override;
  // The mu bins' weights w_bin (nn::WayfastLoss); all 1 until set.
  std::vector<float> LossWeights() const override;
  Status SetLossWeights(const std::vector<float>& weights) override;

  int height() const { return height_; }
  int width() const { return width_; }

 private:
  struct Encoder;
  struct Decoder;

  std::string preset_;
  int height_, width_;
  std::unique_ptr<Encoder> enc_;
  std::unique_ptr<Decoder> dec_;
  Tensor output_;
  Tensor dresize_;
  int out_hw_in_[2] = {0, 0};  // The decoder's output size before the resize.
  nn::WayfastBinWeights bin_weights_ = {1, 1, 1, 1, 1};
};

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_WAYFAST_H_
