#include "common/fl/update_validation.h"

#include <cmath>

#include "common/base/check.h"
#include "common/fl/update_validator.h"
#include "fmt/format.h"

namespace fedec::fl {
namespace {

Status Reject(std::string_view what, std::string_view robot_id, std::string_view detail) {
  return InvalidArgumentError(fmt::format("{} from {}: {}", what, robot_id, detail));
}

}  // namespace

double DeltaL2Norm(const tensor::ModelState& update, const tensor::ModelState& reference) {
  CHECK_EQ(update.tensors.size(), reference.tensors.size());
  double sum = 0.0;
  for (size_t t = 0; t < update.tensors.size(); ++t) {
    const std::vector<float>& u = update.tensors[t].values;
    const std::vector<float>& r = reference.tensors[t].values;
    CHECK_EQ(u.size(), r.size());
    for (size_t i = 0; i < u.size(); ++i) {
      const double d = static_cast<double>(u[i]) - r[i];
      sum += d * d;
    }
  }
  return std::sqrt(sum);
}

Status ValidateUpdate(std::string_view robot_id, const tensor::ModelState& update,
                      int64_t num_samples, const tensor::ModelState& reference,
                      const UpdateLimits& limits) {
  if (num_samples < 1 || num_samples > limits.max_num_samples) {
    return Reject("update", robot_id,
                  fmt::format("num_samples {} is outside [1, {}]", num_samples,
                              limits.max_num_samples));
  }
  UpdateValidator validator(robot_id, reference, limits);
  RETURN_IF_ERROR(validator.CheckTensorCount(update.tensors.size()));
  for (size_t i = 0; i < update.tensors.size(); ++i) {
    RETURN_IF_ERROR(validator.AddTensor(update.tensors[i], reference.tensors[i].values));
  }
  return validator.Finish();
}

Status ValidateEmbedding(std::string_view robot_id, std::span<const float> embedding,
                         const EmbeddingLimits& limits) {
  if (embedding.size() != static_cast<size_t>(limits.dim)) {
    return Reject("embedding", robot_id,
                  fmt::format("length {} is not {}", embedding.size(), limits.dim));
  }
  double sum = 0.0;
  for (size_t i = 0; i < embedding.size(); ++i) {
    if (!std::isfinite(embedding[i])) {
      return Reject("embedding", robot_id,
                    fmt::format("value {} is {}", i, static_cast<double>(embedding[i])));
    }
    sum += static_cast<double>(embedding[i]) * embedding[i];
  }
  const double norm = std::sqrt(sum);
  if (norm == 0.0) return Reject("embedding", robot_id, "all values are zero");
  if (norm > limits.max_l2_norm) {
    return Reject("embedding", robot_id,
                  fmt::format("L2 norm {:.6g} exceeds the bound {:.6g}", norm,
                              limits.max_l2_norm));
  }
  return OkStatus();
}

}  // namespace fedec::fl
