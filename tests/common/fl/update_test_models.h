// What the tests of update validation (ValidateUpdate, UpdateValidator) share: a small
// model with a conv weight, a batch-norm statistic and a bias, an honest update of it
// (+0.01 on every value), and limits that update respects.
#ifndef FEDEC_TESTS_COMMON_FL_UPDATE_TEST_MODELS_H_
#define FEDEC_TESTS_COMMON_FL_UPDATE_TEST_MODELS_H_

#include <limits>

#include "common/fl/update_validation.h"
#include "common/tensor/model_state.h"

namespace fedec::fl::test_models {

inline tensor::ModelState Reference() {
  tensor::ModelState m;
  m.tensors.push_back({"conv.weight", {2, 3}, {0.1f, -0.2f, 0.3f, 0.0f, 0.5f, -0.1f}, true});
  m.tensors.push_back({"bn.running_var", {2}, {1.0f, 1.0f}, false});
  m.tensors.push_back({"head.bias", {1}, {0.0f}, true});
  return m;
}

inline tensor::ModelState Update() {
  tensor::ModelState m = Reference();
  for (auto& t : m.tensors) {
    for (float& v : t.values) v += 0.01f;
  }
  return m;
}

inline constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
inline constexpr float kInf = std::numeric_limits<float>::infinity();

inline constexpr UpdateLimits kLimits{/*max_delta_l2_norm=*/1.0, /*max_l2_norm=*/100.0,
                                      /*max_num_samples=*/100'000};

}  // namespace fedec::fl::test_models

#endif  // FEDEC_TESTS_COMMON_FL_UPDATE_TEST_MODELS_H_
