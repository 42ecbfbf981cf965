#include "common/nn/losses.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::nn {
namespace {

void CheckSameShape(const Tensor& a, const Tensor& b, const char* what) {
  CHECK(a.shape() == b.shape()) << what << ": " << ShapeString(a.shape()) << " vs "
                                << ShapeString(b.shape());
}

int Bin(float mu) { return std::clamp(static_cast<int>(mu / 0.2f), 0, 4); }

float Sign(float x) { return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f); }

}  // namespace

void CountWayfastPathBins(const Tensor& mu, const Tensor& path,
                          std::array<double, kWayfastBins>* counts) {
  CheckSameShape(mu, path, "wayfast path bins");
  for (int64_t i = 0; i < mu.size(); ++i) {
    if (path[i] > 0.5f) (*counts)[static_cast<size_t>(Bin(mu[i]))] += 1.0;
  }
}

WayfastBinWeights WayfastBinWeightsFromCounts(const std::array<double, kWayfastBins>& counts) {
  double total = 0.0;
  for (double c : counts) total += c;
  WayfastBinWeights w{};
  for (size_t b = 0; b < w.size(); ++b) {
    if (!(total > 0.0)) {
      w[b] = 1.0f;
    } else {
      // 0.1 / (count / (total * 0.2)).
      w[b] = counts[b] > 0.0 ? static_cast<float>(0.02 * total / counts[b]) : 0.0f;
    }
  }
  return w;
}

float WayfastLoss(const Tensor& pred, const Tensor& mu, const Tensor& path,
                  const WayfastBinWeights& w_bin, Tensor* grad) {
  CheckSameShape(pred, mu, "wayfast loss");
  CheckSameShape(pred, path, "wayfast loss");
  grad->Resize(pred.shape());
  const float inv_count = 1.0f / static_cast<float>(pred.size());
  double sum = 0.0;
  for (int64_t i = 0; i < pred.size(); ++i) {
    const float w = w_bin[static_cast<size_t>(Bin(mu[i]))] * path[i];
    const float e = pred[i] * path[i] - mu[i];
    sum += static_cast<double>(w * std::fabs(e));
    (*grad)[i] = w * Sign(e) * path[i] * inv_count;
  }
  return static_cast<float>(sum / static_cast<double>(pred.size()));
}

namespace {

template <typename Pointwise>
float MaskedMean(const Tensor& pred, const Tensor& target, const Tensor& mask, Tensor* grad,
                 Pointwise pointwise) {
  CheckSameShape(pred, target, "masked loss");
  CheckSameShape(pred, mask, "masked loss");
  grad->Resize(pred.shape());
  double mask_sum = 0.0;
  for (int64_t i = 0; i < mask.size(); ++i) mask_sum += mask[i];
  const float scale = mask_sum > 0.0 ? static_cast<float>(1.0 / mask_sum) : 0.0f;
  double sum = 0.0;
  for (int64_t i = 0; i < pred.size(); ++i) {
    float d = 0.0f;
    sum += static_cast<double>(mask[i]) * pointwise(pred[i], target[i], &d);
    (*grad)[i] = mask[i] * d * scale;
  }
  return mask_sum > 0.0 ? static_cast<float>(sum / mask_sum) : 0.0f;
}

}  // namespace

float MaskedL1Loss(const Tensor& pred, const Tensor& target, const Tensor& mask, Tensor* grad) {
  return MaskedMean(pred, target, mask, grad, [](float p, float t, float* d) {
    *d = Sign(p - t);
    return static_cast<double>(std::fabs(p - t));
  });
}

float MaskedMseLoss(const Tensor& pred, const Tensor& target, const Tensor& mask,
                    Tensor* grad) {
  return MaskedMean(pred, target, mask, grad, [](float p, float t, float* d) {
    *d = 2.0f * (p - t);
    return static_cast<double>(p - t) * static_cast<double>(p - t);
  });
}

float BceWithLogitsLoss(const Tensor& logits, const Tensor& target, const Tensor& mask,
                        Tensor* grad) {
  return MaskedMean(logits, target, mask, grad, [](float x, float y, float* d) {
    *d = 1.0f / (1.0f + std::exp(-x)) - y;
    return static_cast<double>(std::max(x, 0.0f) - x * y + std::log1p(std::exp(-std::fabs(x))));
  });
}

}  // namespace fedec::nn
