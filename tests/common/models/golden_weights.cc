#include "tests/common/models/golden_weights.h"

#include <cmath>
#include <string>

#include "common/nn/random.h"

namespace fedec::models::testing {
namespace {
bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

void FillGoldenWeights(tensor::ModelState* state) {
  for (size_t k = 0; k < state->tensors.size(); ++k) {
    tensor::NamedTensor& t = state->tensors[k];
    const std::string prefix = t.name.substr(0, t.name.rfind('.'));
    const bool is_bn = state->Find(prefix + ".running_mean") != nullptr;
    float fan_scale = 0.0f;
    if (t.shape.size() >= 2) {
      int64_t fan_in = 1;
      for (size_t d = 1; d < t.shape.size(); ++d) fan_in *= t.shape[d];
      fan_scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(fan_in)));
    }
    for (size_t i = 0; i < t.values.size(); ++i) {
      const float u = nn::HashUniform(1000 + k, i);
      float v;
      if (EndsWith(t.name, "running_mean")) {
        v = 0.1f * u;
      } else if (EndsWith(t.name, "running_var")) {
        v = 1.0f + 0.25f * (u + 1.0f);
      } else if (is_bn && EndsWith(t.name, "weight")) {
        v = 1.0f + 0.1f * u;
      } else if (t.shape.size() >= 2) {
        v = u * fan_scale;
      } else {
        v = 0.1f * u;
      }
      t.values[i] = v;
    }
  }
}

}  // namespace fedec::models::testing
