// The building blocks of WayFAST (MODELS.md), each a small module with forward and
// backward whose tensor names follow the PyTorch peer's modules:
//   ConvBn      conv (no bias) + BatchNorm2d [+ ReLU]   "<p>.<i>" and "<p>.<i+1>"
//   BasicBlock  ResNet-18's block: relu(bn(conv(relu(bn(conv(x))))) + shortcut(x)),
//               shortcut = 1x1 conv + BN when the stride or width changes
//               ("<p>.c1", ".b1", ".c2", ".b2", ".down.0", ".down.1")
//   UpBlock     ConvTranspose 2x2/2 (bias) + BN + ReLU + conv 3x3 + BN + ReLU, or a
//               sigmoid instead of the last ReLU in the final stage
//               ("<p>.t", ".tb", ".c", ".cb")
// Inputs must stay alive and unchanged from Forward to Backward (the layers keep
// pointers to them). Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_MODELS_BLOCKS_H_
#define FEDEC_COMMON_MODELS_BLOCKS_H_

#include <memory>
#include <string>
#include <vector>

#include "common/nn/activations.h"
#include "common/nn/batch_norm2d.h"
#include "common/nn/conv2d.h"
#include "common/nn/conv_transpose2d.h"
#include "common/nn/random.h"
#include "common/nn/tensor.h"

namespace fedec::models {

using nn::Parameter;
using nn::Rng;
using nn::Tensor;

class ConvBn {
 public:
  // Conv "<prefix>.<index>", BN "<prefix>.<index + 1>".
  ConvBn(const std::string& prefix, int index, int cin, int cout, int kernel, int stride,
         int padding, bool relu);
  void Initialize(Rng* rng) { conv_.Initialize(rng); }
  void CollectParameters(std::vector<Parameter*>* out);
  void SetTraining(bool training) { bn_.set_training(training); }
  void set_needs_input_grad(bool needs) { conv_.set_needs_input_grad(needs); }
  const Tensor& Forward(const Tensor& x) { return bn_.Forward(conv_.Forward(x)); }
  const Tensor& Backward(const Tensor& dy) { return conv_.Backward(bn_.Backward(dy)); }

 private:
  nn::Conv2d conv_;
  nn::BatchNorm2d bn_;
};

class BasicBlock {
 public:
  BasicBlock(const std::string& prefix, int cin, int cout, int stride);
  void Initialize(Rng* rng);
  void CollectParameters(std::vector<Parameter*>* out);
  void SetTraining(bool training);
  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

 private:
  nn::Conv2d c1_;
  nn::BatchNorm2d b1_;
  nn::Conv2d c2_;
  nn::BatchNorm2d b2_;
  std::unique_ptr<nn::Conv2d> down_conv_;
  std::unique_ptr<nn::BatchNorm2d> down_bn_;
  Tensor y_;   // relu(main + shortcut)
  Tensor dmain_;  // The gradient through the final ReLU.
  Tensor dx_;
};

class UpBlock {
 public:
  UpBlock(const std::string& prefix, int cin, int cmid, int cout, bool final);
  void Initialize(Rng* rng);
  void CollectParameters(std::vector<Parameter*>* out);
  void SetTraining(bool training);
  const Tensor& Forward(const Tensor& x);
  const Tensor& Backward(const Tensor& dy);

 private:
  bool final_;
  nn::ConvTranspose2d t_;
  nn::BatchNorm2d tb_;
  nn::Conv2d c_;
  nn::BatchNorm2d cb_;
  nn::Sigmoid sigmoid_;
};

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_BLOCKS_H_
