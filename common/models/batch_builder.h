// BatchBuilder: turns data::Samples (the on-disk bytes of the WayFAST format) into a
// normalised, optionally augmented models::Batch for a preset, as MODELS.md specifies.
//
// WayFAST presets:
//   image  BGR -> RGB, / 255, then (x - mean) / std with ImageNet's mean
//          (0.485, 0.456, 0.406) and std (0.229, 0.224, 0.225);
//   depth  millimetres -> metres, then (d - 3.5235) / 10.6645 (0 mm, "no return",
//          stays 0 m);
//   label  mu / 255;  mask  path > 127 (0/1).
// BADGR presets:
//   image  BGR -> RGB, / 255 * 2 - 1 (to [-1, 1]);
//   actions (v, omega): v in [0.75, 1.25] -> (v - 1) / 0.25, omega in [-1, 1] as is,
//          both clamped to [-1, 1]; label collision[t]; mask 1 - done[t].
// Class balance (BADGR, CollisionWeighting::kBalanced, the default): collision steps are
//          rare (5-13 % of the kept steps in the synthetic fleet), and with the plain mask
//          the lite models trained Local, FedAvg and Fed-EC predicted about the base rate
//          everywhere (held-out AUC 0.63-0.72, recall 0 at p >= 0.5). So the mask of each
//          kept step is scaled by kept / (2 * positives) or kept / (2 * negatives) of the
//          batch (when both classes are present): the loss's masked mean is then the mean
//          of the two classes' mean losses, as WayFAST's loss balances its bins. This is
//          ours; BADGR's reference loss is unweighted (kNone).
// A sample whose size differs from the preset's input is resized with cv::resize
// (bilinear for colour, nearest for depth, path and mu, so that labels stay labels).
//
// Augmentation (training only), drawn per sample from the caller's Rng:
//   ColorJitter 0.1: brightness, contrast and saturation factors uniform in [0.9, 1.1]
//          and a hue shift uniform in [-0.1, 0.1] of a turn, applied in that fixed
//          order (torchvision draws the order at random) on the RGB image in [0, 1];
//   horizontal flip with probability 0.5 (WayFAST only: colour, depth, path and mu are
//          flipped together; a BADGR flip would also need its actions mirrored).
//
// Thread-safety: const methods are thread-safe; each caller passes its own Rng.
#ifndef FEDEC_COMMON_MODELS_BATCH_BUILDER_H_
#define FEDEC_COMMON_MODELS_BATCH_BUILDER_H_

#include <array>
#include <vector>

#include "common/base/status.h"
#include "common/data/sample.h"
#include "common/models/model.h"
#include "common/models/presets.h"
#include "common/nn/random.h"

namespace fedec::models {

// A BADGR action (v m/s, omega rad/s) as the network reads it (see above).
std::array<float, 2> NormalizedBadgrAction(const std::array<float, 2>& action);

enum class CollisionWeighting { kNone, kBalanced };

struct AugmentOptions {
  float color_jitter = 0.1f;      // 0 disables.
  float flip_probability = 0.5f;  // 0 disables.
};

class BatchBuilder {
 public:
  BatchBuilder(PresetInfo preset, AugmentOptions augment = {},
               CollisionWeighting weighting = CollisionWeighting::kBalanced);

  // Fills `batch` from `samples` (resizing its tensors); augments when `rng` is not null.
  // Errors name the sample's position and what is missing or wrong (an empty image, a
  // wrong type, an action sequence of another length).
  // REQUIRES: !samples.empty().
  [[nodiscard]] Status Build(const std::vector<data::Sample>& samples, nn::Rng* rng,
                             Batch* batch) const;

  const PresetInfo& preset() const { return preset_; }

 private:
  Status AddWayfast(const data::Sample& s, int index, nn::Rng* rng, Batch* batch) const;
  Status AddBadgr(const data::Sample& s, int index, nn::Rng* rng, Batch* batch) const;

  void BalanceCollisions(Batch* batch) const;

  PresetInfo preset_;
  CollisionWeighting weighting_;
  AugmentOptions augment_;
};

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_BATCH_BUILDER_H_
