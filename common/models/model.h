// Model: a network of fedec::nn layers with hand-written forward and backward passes,
// and its FL view, an ordered list of named tensors (parameters and batch-norm running
// statistics) in the PyTorch peer's state_dict order and names.
//
// A training step is ZeroGrad(); out = Forward(batch); Loss(batch, out, &grad);
// Backward(grad); optimizer step over parameters(). Forward's output and every cached
// activation belong to the model and stay valid until the next Forward.
//
// Thread-safety: not thread-safe; a model is trained by one loop at a time (layers use
// the nn thread pool internally).
#ifndef FEDEC_COMMON_MODELS_MODEL_H_
#define FEDEC_COMMON_MODELS_MODEL_H_

#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/nn/tensor.h"
#include "common/tensor/model_state.h"

namespace fedec::models {

using nn::Parameter;
using nn::Tensor;

// One batch of network inputs and labels, already normalised (see batch_builder.h).
struct Batch {
  Tensor image;    // [N, 3, H, W] RGB (both models).
  Tensor depth;    // [N, 1, H, W] normalised depth (WayFAST).
  Tensor actions;  // [N, T, 2] normalised (v, omega) (BADGR).
  Tensor label;    // WayFAST: mu in [0, 1], [N, 1, H, W]; BADGR: collision 0/1, [N, T].
  Tensor mask;     // WayFAST: path 0/1, [N, 1, H, W]; BADGR: 1 until done, [N, T].
  int size() const { return image.rank() > 0 ? image.dim(0) : 0; }
};

class Model {
 public:
  virtual ~Model() = default;

  virtual std::string preset() const = 0;
  // The output for `batch`: WayFAST [N, 1, H, W] in (0, 1); BADGR [N, T] logits.
  virtual const Tensor& Forward(const Batch& batch) = 0;
  // The training loss of MODELS.md for `output` (WayFAST: masked class-balanced L1;
  // BADGR: BCE with logits masked per step); writes d(loss)/d(output) into `grad`.
  virtual float Loss(const Batch& batch, const Tensor& output, Tensor* grad) const = 0;
  // REQUIRES: Forward ran; grad has the output's shape. Adds into every parameter grad.
  virtual void Backward(const Tensor& grad_output) = 0;
  // Training (batch statistics) or evaluation (running statistics) batch norm.
  virtual void SetTraining(bool training) = 0;

  // Loss weights fixed over a data set, not per batch (WayFAST: one per mu bin, MODELS.md;
  // BADGR: none). Trainer::Train sets them from its training split before the first
  // epoch (ComputeLossWeights); a caller may set fixed ones so that models are scored
  // alike. Empty: the model has none.
  virtual std::vector<float> LossWeights() const { return {}; }
  // INVALID_ARGUMENT for the wrong count or a negative or non-finite value.
  virtual Status SetLossWeights(const std::vector<float>& weights);

  // Every tensor in state_dict order (parameters and statistics).
  const std::vector<Parameter*>& tensors() const { return tensors_; }
  // Only the trainable ones.
  std::vector<Parameter*> parameters() const;
  // The number of trainable values (the peer's `--count`).
  int64_t ParameterCount() const;
  void ZeroGrad();

  // A copy of every tensor, row-major, with is_parameter set.
  tensor::ModelState ToModelState() const;
  // Copies values from `state`, which must have this model's layout exactly (names,
  // order, shapes); on error the model is unchanged and the error names the difference.
  [[nodiscard]] Status LoadModelState(const tensor::ModelState& state);

 protected:
  std::vector<Parameter*> tensors_;
};

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_MODEL_H_
