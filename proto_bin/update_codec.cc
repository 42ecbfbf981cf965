#include "proto_bin/update_codec.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/half_float.h"
#include "proto_bin/tensor_codec.h"

namespace fedec::proto {
namespace {

StatusOr<tensor::ModelState> Combine(const tensor::ModelState& a, const tensor::ModelState& b,
                                     float sign, const char* what) {
  Status s = a.CheckSameLayout(b);
  if (!s.ok()) return InvalidArgumentError(fmt::format("{}: {}", what, s.message()));
  tensor::ModelState out = a;
  for (size_t i = 0; i < out.tensors.size(); ++i) {
    std::vector<float>& v = out.tensors[i].values;
    const std::vector<float>& w = b.tensors[i].values;
    for (size_t j = 0; j < v.size(); ++j) v[j] += sign * w[j];
  }
  return out;
}

}  // namespace

StatusOr<tensor::ModelState> ComputeDelta(const tensor::ModelState& local,
                                          const tensor::ModelState& base) {
  return Combine(local, base, -1.0f, "computing a delta against the base model");
}

StatusOr<tensor::ModelState> ApplyDelta(const tensor::ModelState& base,
                                        const tensor::ModelState& delta) {
  return Combine(base, delta, 1.0f, "applying a delta to the base model");
}

TopKCompressor::TopKCompressor(const TopKOptions& options) : options_(options) {
  CHECK(options.density > 0 && options.density <= 1) << options.density;
}

void TopKCompressor::CompressTensor(tensor::NamedTensor& update,
                                    std::vector<float>& residual) const {
  std::vector<float>& u = update.values;
  const size_t n = u.size();
  const size_t k = std::min(n, static_cast<size_t>(std::ceil(options_.density * double(n))));
  float threshold = 0;
  if (k < n) {
    std::vector<float> magnitudes(n);
    for (size_t i = 0; i < n; ++i) magnitudes[i] = std::fabs(u[i]);
    std::nth_element(magnitudes.begin(), magnitudes.begin() + (n - k), magnitudes.end());
    threshold = magnitudes[n - k];
  }
  // Entries above the threshold are all kept; ties at it fill the remaining slots in
  // position order, so that exactly k entries are kept.
  size_t ties_left = k;
  if (k < n) {
    for (size_t i = 0; i < n; ++i) ties_left -= std::fabs(u[i]) > threshold ? 1 : 0;
  }
  std::vector<float> kept(n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    const float m = std::fabs(u[i]);
    bool keep = k == n || m > threshold;
    if (!keep && m == threshold && ties_left > 0) {
      keep = true;
      --ties_left;
    }
    if (keep) kept[i] = u[i];
  }
  const float scale = options_.int8_values ? SparseInt8Scale(kept) : 0.0f;
  for (size_t i = 0; i < n; ++i) {
    float sent = kept[i];
    if (options_.int8_values) {
      sent = scale > 0 ? static_cast<float>(QuantizeSymmetricInt8(sent, scale)) * scale : 0.0f;
    } else if (options_.fp16_values) {
      sent = RoundToHalf(sent);
    }
    residual[i] = u[i] - sent;
    u[i] = sent;
  }
}

tensor::ModelState TopKCompressor::Compress(const tensor::ModelState& delta) {
  if (!residual_.CheckSameLayout(delta).ok()) {
    residual_ = delta;
    for (auto& t : residual_.tensors) std::fill(t.values.begin(), t.values.end(), 0.0f);
  }
  tensor::ModelState update = delta;
  for (size_t i = 0; i < update.tensors.size(); ++i) {
    tensor::NamedTensor& t = update.tensors[i];
    std::vector<float>& r = residual_.tensors[i].values;
    if (t.numel() < options_.min_elements) {
      std::fill(r.begin(), r.end(), 0.0f);
      continue;
    }
    for (size_t j = 0; j < t.values.size(); ++j) t.values[j] += r[j];
    CompressTensor(t, r);
  }
  return update;
}

}  // namespace fedec::proto
