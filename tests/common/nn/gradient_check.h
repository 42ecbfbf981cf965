// A numerical gradient checker for the nn layer tests (dlib's test_layer in spirit).
//
// The scalar checked is L = sum_i r_i * y_i for a fixed pseudo-random r, so every output
// element contributes. For each target tensor, up to `max_checks` elements (spread over
// the tensor) are perturbed by +-eps and the central difference of L is compared with
// the analytic gradient the layer's backward produced for dy = r.
#ifndef FEDEC_TESTS_COMMON_NN_GRADIENT_CHECK_H_
#define FEDEC_TESTS_COMMON_NN_GRADIENT_CHECK_H_

#include <functional>
#include <string>
#include <vector>

#include "common/nn/tensor.h"

namespace fedec::nn::testing {

struct GradTarget {
  std::string name;
  Tensor* value;                         // Perturbed in place (restored afterwards).
  std::function<Tensor()> analytic_grad;  // Read after backward.
};

struct GradCheckOptions {
  float eps = 1e-2f;
  float tolerance = 1e-2f;  // On |num - ana| / max(1, |num|, |ana|).
  int max_checks = 24;
};

// `forward` recomputes the output from the current values; `backward` zeroes the
// parameter gradients it owns, then runs backward with the given dy.
// Returns the number of mismatches (and reports each with ADD_FAILURE).
int CheckGradients(const std::function<const Tensor&()>& forward,
                   const std::function<void(const Tensor&)>& backward,
                   const std::vector<GradTarget>& targets,
                   const GradCheckOptions& options = {});

// A tensor of `shape` with HashUniform(seed, i) * scale values.
Tensor RandomTensor(const Shape& shape, uint64_t seed, float scale = 1.0f);

}  // namespace fedec::nn::testing

#endif  // FEDEC_TESTS_COMMON_NN_GRADIENT_CHECK_H_
