// ImageStatsEmbedder: the built-in embedder (`imagestats`), a fixed hand-made descriptor
// of what tells outdoor environments apart, computed from the colour and depth images:
//
//   group     dims  what
//   colour      16  HSV histogram: 12 hue bins weighted by saturation, 4 value bins of
//                   the unsaturated pixels
//   layout      18  mean and standard deviation of B, G, R in the top, middle and bottom
//                   thirds of the image
//   texture     16  mean gradient magnitude and Laplacian energy per third (6), gradient
//                   orientation histogram weighted by magnitude (8), fine/coarse local
//                   contrast (2)
//   depth       15  histogram of log depth, 0.25-20 m (10), share of no-return pixels,
//                   mean log depth per third (3), mean depth gradient
//
// Each group is L2-normalised and weighted, then the whole 65-d vector is L2-normalised,
// so no group dominates by its units. Images of any size are accepted.
//
// Thread-safety: stateless; Embed is safe from several threads.
#ifndef FEDEC_COMMON_EMBED_IMAGESTATS_EMBEDDER_H_
#define FEDEC_COMMON_EMBED_IMAGESTATS_EMBEDDER_H_

#include "common/embed/embedder.h"

namespace fedec::embed {

class ImageStatsEmbedder final : public Embedder {
 public:
  static constexpr int kDim = 65;
  std::string name() const override { return "imagestats"; }
  int dim() const override { return kDim; }
  // Errors: colour not CV_8UC3, depth not CV_16UC1 of the same size.
  StatusOr<std::vector<float>> Embed(const data::Sample& sample) override;
};

}  // namespace fedec::embed

#endif  // FEDEC_COMMON_EMBED_IMAGESTATS_EMBEDDER_H_
