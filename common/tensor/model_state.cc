#include "common/tensor/model_state.h"

#include <cmath>
#include <limits>
#include <unordered_set>

#include "fmt/format.h"
#include "fmt/ranges.h"

namespace fedec::tensor {

int64_t ShapeElements(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) return -1;
    if (d != 0 && n > std::numeric_limits<int64_t>::max() / d) return -1;
    n *= d;
  }
  return n;
}

std::string ShapeToString(const std::vector<int64_t>& shape) {
  return fmt::format("[{}]", fmt::join(shape, ", "));
}

int64_t ModelState::TotalElements() const {
  int64_t n = 0;
  for (const auto& t : tensors) n += t.numel();
  return n;
}

int64_t ModelState::ParameterElements() const {
  int64_t n = 0;
  for (const auto& t : tensors) {
    if (t.is_parameter) n += t.numel();
  }
  return n;
}

const NamedTensor* ModelState::Find(const std::string& name) const {
  for (const auto& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

Status ModelState::CheckWellFormed() const {
  std::unordered_set<std::string> names;
  for (size_t i = 0; i < tensors.size(); ++i) {
    const NamedTensor& t = tensors[i];
    if (t.name.empty()) return InvalidArgumentError(fmt::format("tensor {} has no name", i));
    if (!names.insert(t.name).second) {
      return InvalidArgumentError(fmt::format("tensor name '{}' appears twice", t.name));
    }
    int64_t expected = ShapeElements(t.shape);
    if (expected != t.numel()) {
      return InvalidArgumentError(fmt::format("tensor '{}' of shape {} holds {} values",
                                              t.name, ShapeToString(t.shape), t.numel()));
    }
  }
  return OkStatus();
}

Status ModelState::CheckSameLayout(const ModelState& other) const {
  if (tensors.size() != other.tensors.size()) {
    return InvalidArgumentError(fmt::format("model has {} tensors, expected {}",
                                            other.tensors.size(), tensors.size()));
  }
  for (size_t i = 0; i < tensors.size(); ++i) {
    const NamedTensor& a = tensors[i];
    const NamedTensor& b = other.tensors[i];
    if (a.name != b.name) {
      return InvalidArgumentError(
          fmt::format("tensor {} is named '{}', expected '{}'", i, b.name, a.name));
    }
    if (a.shape != b.shape) {
      return InvalidArgumentError(fmt::format("tensor '{}' has shape {}, expected {}",
                                              a.name, ShapeToString(b.shape),
                                              ShapeToString(a.shape)));
    }
  }
  return OkStatus();
}

Status ModelState::CheckFinite() const {
  for (const auto& t : tensors) {
    for (size_t i = 0; i < t.values.size(); ++i) {
      if (!std::isfinite(t.values[i])) {
        return InvalidArgumentError(fmt::format("tensor '{}' holds {} at index {}", t.name,
                                                t.values[i], i));
      }
    }
  }
  return OkStatus();
}

double ModelState::L2Norm() const {
  double sum = 0;
  for (const auto& t : tensors) {
    for (float v : t.values) sum += static_cast<double>(v) * v;
  }
  return std::sqrt(sum);
}

}  // namespace fedec::tensor
