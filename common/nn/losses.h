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
// with five bins of width 0.2 over [0, 1] (mu = 1 falls in the last). The weights w_bin
// are fixed over a training set, not per batch (WayfastBinWeightsFromCounts). `path` is
// the 0/1 footprint mask; mu is 0 off the path. With no path pixel the loss is 0. The
// gradient of |.| at 0 is 0, as in PyTorch.
// REQUIRES: pred, mu and path have equal shapes.
inline constexpr int kWayfastBins = 5;
using WayfastBinWeights = std::array<float, kWayfastBins>;
float WayfastLoss(const Tensor& pred, const Tensor& mu, const Tensor& path,
                  const WayfastBinWeights& w_bin, Tensor* grad);

// Adds the path pixels (path > 0.5) of mu to counts[bin(mu)].
// REQUIRES: mu and path have equal shapes.
void CountWayfastPathBins(const Tensor& mu, const Tensor& path,
                          std::array<double, kWayfastBins>* counts);

// The WayFAST reference's weights (matval/WayFAST, utils/dataloader.py, prepare_weights):
// the histogram of mu over every path pixel of the training set as a density
// (np.histogram(..., bins=5, range=(0, 1), density=True): count / (total * 0.2)), then
// w_bin = 0.1 / density, i.e. 0.02 * total / count. An empty bin gets weight 0 (the
// reference divides by zero there); with no path pixel at all every weight is 1.
WayfastBinWeights WayfastBinWeightsFromCounts(const std::array<double, kWayfastBins>& counts);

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
