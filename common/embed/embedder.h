// Embedder: the fixed function f of Fed-EC that maps one sample's image to a vector, so
// that the mean of f over a robot's dataset (V_r, the only thing about its data a robot
// shares) can be compared between robots. Every robot of a fleet must use the same
// embedder, or distances mean nothing.
//
// Specs (the --embedder flag):
//   imagestats   built in, no files: colour, texture, gradient and depth statistics,
//                L2-normalised (imagestats_embedder.h)
//   onnx:PATH    a torchvision ResNet-18 without its classifier exported to ONNX
//                (tools/scripts/export_resnet18_onnx.py), run by OpenCV dnn
//                (onnx_embedder.h)
//
// Thread-safety: an Embedder is not thread-safe (OpenCV nets keep state); use one per
// thread.
#ifndef FEDEC_COMMON_EMBED_EMBEDDER_H_
#define FEDEC_COMMON_EMBED_EMBEDDER_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/sample.h"

namespace fedec::embed {

class Embedder {
 public:
  virtual ~Embedder() = default;
  // The spec that makes this embedder ("imagestats", "onnx:/path/model.onnx").
  virtual std::string name() const = 0;
  virtual int dim() const = 0;
  // The embedding of one sample (dim() floats). Errors name what was wrong with it.
  virtual StatusOr<std::vector<float>> Embed(const data::Sample& sample) = 0;
};

// Errors: an unknown spec (listing the known ones), an ONNX file that does not load.
StatusOr<std::unique_ptr<Embedder>> MakeEmbedder(std::string_view spec);

// progress(samples embedded so far, total).
using EmbedProgress = std::function<void(size_t done, size_t total)>;

// V = (1/n) sum_i f(I_i) over the first n = min(max_samples, size) samples of `source`
// (all when max_samples is 0). Errors: an empty source, a sample that fails to load or
// embed (its error, with the index).
StatusOr<std::vector<float>> MeanEmbedding(const data::SampleSource& source, Embedder& embedder,
                                           size_t max_samples = 0,
                                           const EmbedProgress& progress = nullptr);

// Euclidean distance. REQUIRES: equal sizes.
float EmbeddingDistance(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace fedec::embed

#endif  // FEDEC_COMMON_EMBED_EMBEDDER_H_
