// BatchNorm2d: per-channel batch normalisation of NCHW tensors, PyTorch's nn.BatchNorm2d
// (affine, track_running_stats, eps 1e-5, momentum 0.1), optionally fused with a
// following ReLU (one pass over memory instead of two).
//
// Training mode normalises with the batch's mean and biased variance over N*H*W and
// updates running_mean / running_var (the latter with the unbiased variance):
//   running = (1 - momentum) * running + momentum * batch_statistic.
// Evaluation mode normalises with the running statistics.
//
// Tensors in state_dict order: weight, bias (parameters), running_mean, running_var
// (is_parameter false). PyTorch's num_batches_tracked is not kept (unused with a fixed
// momentum); see safetensors.h.
//
// Forward keeps a pointer to its input (alive and unchanged until Backward).
// Thread-safety: not thread-safe. Channels are spread over the threads.
#ifndef FEDEC_COMMON_NN_BATCH_NORM2D_H_
#define FEDEC_COMMON_NN_BATCH_NORM2D_H_

#include <string>
#include <vector>

#include "common/nn/tensor.h"

namespace fedec::nn {

class BatchNorm2d {
 public:
  BatchNorm2d(const std::string& name, int channels, bool fused_relu = false);

  void CollectParameters(std::vector<Parameter*>* out);
  void set_training(bool training) { training_ = training; }
  bool training() const { return training_; }

  // REQUIRES: x is [N, C, H, W]; in training mode N*H*W >= 2.
  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

  Parameter weight;
  Parameter bias;
  Parameter running_mean;
  Parameter running_var;

  static constexpr float kEps = 1e-5f;
  static constexpr float kMomentum = 0.1f;

 private:
  int channels_;
  bool fused_relu_;
  bool training_ = true;
  bool forward_was_training_ = true;
  const Tensor* x_ = nullptr;
  Tensor y_;
  Tensor dx_;
  std::vector<float> mean_;     // The statistics the last Forward normalised with.
  std::vector<float> inv_std_;
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_BATCH_NORM2D_H_
