#include "common/embed/embedder.h"

#include <cmath>

#include "common/base/check.h"
#include "common/embed/imagestats_embedder.h"
#include "common/embed/onnx_embedder.h"
#include "fmt/format.h"

namespace fedec::embed {

StatusOr<std::unique_ptr<Embedder>> MakeEmbedder(std::string_view spec) {
  if (spec == "imagestats") return std::unique_ptr<Embedder>(new ImageStatsEmbedder());
  if (spec.starts_with("onnx:")) {
    ASSIGN_OR_RETURN(auto onnx, OnnxEmbedder::Load(std::string(spec.substr(5))));
    return std::unique_ptr<Embedder>(std::move(onnx));
  }
  return InvalidArgumentError(
      fmt::format("unknown embedder '{}' (known: imagestats, onnx:PATH)", spec));
}

StatusOr<std::vector<float>> MeanEmbedding(const data::SampleSource& source, Embedder& embedder,
                                           size_t max_samples, const EmbedProgress& progress) {
  size_t n = source.size();
  if (max_samples > 0 && max_samples < n) n = max_samples;
  if (n == 0) return InvalidArgumentError("mean embedding of an empty dataset");
  std::vector<double> sum(static_cast<size_t>(embedder.dim()), 0.0);
  for (size_t i = 0; i < n; ++i) {
    StatusOr<data::Sample> sample = source.Get(i);
    if (!sample.ok()) return sample.status().WithContext(fmt::format("embedding sample {}", i));
    StatusOr<std::vector<float>> v = embedder.Embed(*sample);
    if (!v.ok()) return v.status().WithContext(fmt::format("embedding sample {}", i));
    CHECK_EQ(v->size(), sum.size());
    for (size_t k = 0; k < sum.size(); ++k) sum[k] += (*v)[k];
    if (progress) progress(i + 1, n);
  }
  std::vector<float> mean(sum.size());
  for (size_t k = 0; k < sum.size(); ++k) mean[k] = static_cast<float>(sum[k] / n);
  return mean;
}

float EmbeddingDistance(const std::vector<float>& a, const std::vector<float>& b) {
  CHECK_EQ(a.size(), b.size());
  double d = 0;
  for (size_t k = 0; k < a.size(); ++k) d += (double{a[k]} - b[k]) * (double{a[k]} - b[k]);
  return static_cast<float>(std::sqrt(d));
}

}  // namespace fedec::embed
