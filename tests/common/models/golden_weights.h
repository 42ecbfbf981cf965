// The deterministic weights of the golden tests, the C++ twin of golden_weights() in
// tests/data/nn/make_golden.py: tensor k of a model's state gets value i =
// HashUniform(1000 + k, i) scaled by a rule on its name and shape.
#ifndef FEDEC_TESTS_COMMON_MODELS_GOLDEN_WEIGHTS_H_
#define FEDEC_TESTS_COMMON_MODELS_GOLDEN_WEIGHTS_H_

#include "common/tensor/model_state.h"

namespace fedec::models::testing {

void FillGoldenWeights(tensor::ModelState* state);

}  // namespace fedec::models::testing

#endif  // FEDEC_TESTS_COMMON_MODELS_GOLDEN_WEIGHTS_H_
