#include "common/fl/update_validation.h"

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/fl/update_test_models.h"

namespace fedec::fl {
namespace {

using ::testing::HasSubstr;
using tensor::ModelState;

using test_models::kInf;
using test_models::kLimits;
using test_models::kNan;
using test_models::Reference;
using test_models::Update;

TEST(ValidateUpdate, AcceptsAnHonestUpdate) {
  EXPECT_TRUE(ValidateUpdate("robot-1", Update(), 700, Reference(), kLimits).ok());
}

struct PoisonCase {
  const char* name;
  std::function<void(ModelState&)> poison;
  int64_t num_samples;
  const char* message;
};

TEST(ValidateUpdate, RejectsEachPoisonedUpdateNamingRobotTensorAndValue) {
  const PoisonCase cases[] = {
      {"one NaN", [](ModelState& m) { m.tensors[0].values[4] = kNan; }, 700,
       "update from robot-7: tensor 'conv.weight' value 4 is nan"},
      {"one Inf", [](ModelState& m) { m.tensors[2].values[0] = -kInf; }, 700,
       "tensor 'head.bias' value 0 is -inf"},
      {"missing layer", [](ModelState& m) { m.tensors.pop_back(); }, 700,
       "model has 2 tensors, expected 3"},
      {"extra layer", [](ModelState& m) { m.tensors.push_back({"x", {1}, {0.0f}, true}); },
       700, "model has 4 tensors, expected 3"},
      {"renamed layer", [](ModelState& m) { m.tensors[1].name = "bn.running_mean"; }, 700,
       "tensor 1 is named 'bn.running_mean', expected 'bn.running_var'"},
      {"wrong shape", [](ModelState& m) { m.tensors[0].shape = {3, 2}; }, 700,
       "tensor 'conv.weight' has shape [3, 2], expected [2, 3]"},
      {"values do not fill the shape", [](ModelState& m) { m.tensors[0].values.pop_back(); },
       700, "tensor 'conv.weight' of shape [2, 3] holds 5 values"},
      {"x1000 norm", [](ModelState& m) {
         for (auto& t : m.tensors) for (float& v : t.values) v *= 1000.0f;
       }, 700, "update from robot-7: L2 norm 1566.17 exceeds the bound 100"},
      {"sign flip x10", [](ModelState& m) {
         for (auto& t : m.tensors) for (float& v : t.values) v *= -10.0f;
       }, 700, "delta L2 norm"},
      {"num_examples 1e9", [](ModelState&) {}, 1'000'000'000,
       "num_samples 1000000000 is outside [1, 100000]"},
      {"num_examples 0", [](ModelState&) {}, 0, "num_samples 0 is outside"},
      {"negative num_examples", [](ModelState&) {}, -5, "num_samples -5 is outside"},
  };
  for (const PoisonCase& c : cases) {
    ModelState m = Update();
    c.poison(m);
    Status s = ValidateUpdate("robot-7", m, c.num_samples, Reference(), kLimits);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.message)) << c.name << ": " << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr("robot-7")) << c.name;
  }
}

TEST(ValidateUpdate, NormBoundsOfZeroAreDisabled) {
  ModelState m = Update();
  for (auto& t : m.tensors) for (float& v : t.values) v *= 1000.0f;
  EXPECT_TRUE(ValidateUpdate("r", m, 10, Reference(), UpdateLimits{0, 0, 100}).ok());
}

TEST(DeltaL2Norm, IsTheNormOfTheDifference) {
  EXPECT_NEAR(DeltaL2Norm(Update(), Reference()), 0.01 * 3.0, 1e-6);  // sqrt(9) * 0.01.
}

struct EmbeddingCase {
  const char* name;
  std::vector<float> embedding;
  const char* message;
};

TEST(ValidateEmbedding, RejectsEachPoisonedEmbedding) {
  const EmbeddingLimits limits{4, 10.0};
  EXPECT_TRUE(ValidateEmbedding("r", std::vector<float>{0.5f, 0.5f, 0.5f, 0.5f}, limits).ok());
  const EmbeddingCase cases[] = {
      {"NaN", {0.5f, kNan, 0.5f, 0.5f}, "embedding from robot-2: value 1 is nan"},
      {"Inf", {0.5f, 0.5f, 0.5f, kInf}, "value 3 is inf"},
      {"all zero", {0.0f, 0.0f, 0.0f, 0.0f}, "all values are zero"},
      {"huge norm", {1e6f, 0.0f, 0.0f, 0.0f}, "L2 norm 1e+06 exceeds the bound 10"},
      {"too short", {0.5f, 0.5f, 0.5f}, "length 3 is not 4"},
      {"too long", {0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, "length 5 is not 4"},
      {"empty", {}, "length 0 is not 4"},
  };
  for (const EmbeddingCase& c : cases) {
    Status s = ValidateEmbedding("robot-2", c.embedding, limits);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.message)) << c.name << ": " << s;
  }
}

}  // namespace
}  // namespace fedec::fl
