// Training losses. Each returns the loss value and writes d(loss)/d(prediction) into
// `grad` (shaped like the prediction). Sums are taken in double, in index order.
//
// Thread-safety: pure functions over caller-owned tensors.
#ifndef FEDEC_COMMON_NN_LOSSES_H_
#define FEDEC_COMMON_NN_LOSSES_H_

#include <array>

#include "common/nn/tensor.h"

namespace fedec::nn {

// WayFAST's masked, class-balanced L1 (MODELS.md):
//   loss = mean over all P pixels of  w * |pred * path - mu|,  w = w_bin[bin(mu)] * path
// with five bins of width 0.2 over [0, 1] (mu = 1 falls in the last) and
//   w_bin[b] = 1 - (fraction of the batch's path pixels whose mu falls in bin b).
// `path` is the 0/1 footprint mask; mu is 0 off the path. With no path pixel the loss
// is 0. The gradient of |.| at 0 is 0, as in PyTorch.
// REQUIRES: pred, mu and path have equal shapes.
float WayfastLoss(const Tensor& pred, const Tensor& mu, const Tensor& path, Tensor* grad);

// The class weights WayfastLoss uses for this batch.
std::array<float, 5> WayfastBinWeights(const Tensor& mu, const Tensor& path);

// Masked L1 and MSE: sum(mask * |pred - target|) / sum(mask) (squared for MSE); 0 when
// the mask is empty. REQUIRES: equal shapes; mask values in [0, 1].
float MaskedL1Loss(const Tensor& pred, const Tensor& target, const Tensor& mask, Tensor* grad);
float MaskedMseLoss(const Tensor& pred, const Tensor& target, const Tensor& mask, Tensor* grad);

// Binary cross-entropy with logits, masked per step:
//   sum(mask * (max(x, 0) - x * y + log(1 + exp(-|x|)))) / sum(mask)
// (PyTorch's binary_cross_entropy_with_logits when the mask is all ones).
float BceWithLogitsLoss(const Tensor& logits, const Tensor& target, const Tensor& mask,
                        Tensor* grad);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_LOSSES_H_
