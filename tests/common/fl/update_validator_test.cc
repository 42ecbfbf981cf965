// UpdateValidator: tensor by tensor, the verdict and the message ValidateUpdate gives the
// whole model; deltas are checked as the model they make on their base.
#include "common/fl/update_validator.h"

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "fmt/format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/fl/update_test_models.h"

namespace fedec::fl {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;
using ::testing::HasSubstr;

using test_models::kInf;
using test_models::kLimits;
using test_models::kNan;
using test_models::Reference;

// `m` with every value v replaced by scale * v + step.
ModelState Changed(ModelState m, float scale, float step) {
  for (NamedTensor& t : m.tensors) {
    for (float& v : t.values) v = scale * v + step;
  }
  return m;
}
ModelState Stepped(const ModelState& base, float step) { return Changed(base, 1.0f, step); }
// The layout of `m` with every value `value`.
ModelState Filled(const ModelState& m, float value) { return Changed(m, 0.0f, value); }

// The validator's verdict on `update`, fed tensor by tensor with the base's values.
Status TensorByTensor(const ModelState& update, const ModelState& base) {
  UpdateValidator validator("robot-7", base, kLimits);
  for (size_t i = 0; i < update.tensors.size(); ++i) {
    std::span<const float> base_values;
    if (i < base.tensors.size()) base_values = base.tensors[i].values;
    if (Status s = validator.AddTensor(update.tensors[i], base_values); !s.ok()) return s;
  }
  return validator.Finish();
}

struct Case {
  const char* name;
  std::function<void(ModelState&)> change;
};

TEST(UpdateValidator, GivesValidateUpdatesVerdictAndMessageTensorByTensor) {
  const Case cases[] = {
      {"honest", [](ModelState&) {}},
      {"one NaN", [](ModelState& m) { m.tensors[0].values[4] = kNan; }},
      {"one -Inf", [](ModelState& m) { m.tensors[2].values[0] = -kInf; }},
      {"missing layer", [](ModelState& m) { m.tensors.pop_back(); }},
      {"renamed layer", [](ModelState& m) { m.tensors[1].name = "bn.running_mean"; }},
      {"wrong shape",
       [](ModelState& m) {
         m.tensors[0].shape = {3, 2};
       }},
      {"values do not fill the shape", [](ModelState& m) { m.tensors[0].values.pop_back(); }},
      {"x1000 norm", [](ModelState& m) { m = Changed(m, 1000.0f, 0.0f); }},
      {"sign flip x10", [](ModelState& m) { m = Changed(m, -10.0f, 0.0f); }},
  };
  const ModelState base = Reference();
  for (const Case& c : cases) {
    ModelState update = test_models::Update();
    c.change(update);
    const Status whole = ValidateUpdate("robot-7", update, 700, base, kLimits);
    const Status streamed = TensorByTensor(update, base);
    EXPECT_EQ(whole.ok(), std::string(c.name) == "honest") << c.name << ": " << whole;
    EXPECT_EQ(streamed, whole) << c.name;
  }
}

TEST(UpdateValidator, RefusesATensorPastTheLayoutAsItArrives) {
  const ModelState base = Reference();
  UpdateValidator validator("robot-7", base, kLimits);
  for (const NamedTensor& t : Stepped(base, 0.01f).tensors) {
    ASSERT_TRUE(validator.AddTensor(t, {}).ok());
  }
  Status extra = validator.AddTensor({"extra", {1}, {0.0f}, true}, {});
  EXPECT_EQ(extra.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(extra.message()),
              HasSubstr("update from robot-7: model has more than the 3 tensors expected"));
}

TEST(UpdateValidator, AMissingTensorIsRefusedByFinish) {
  const ModelState base = Reference();
  UpdateValidator validator("robot-7", base, kLimits);
  ASSERT_TRUE(validator.AddTensor(base.tensors[0], base.tensors[0].values).ok());
  EXPECT_EQ(validator.tensors_checked(), 1u);
  EXPECT_THAT(std::string(validator.Finish().message()),
              HasSubstr("model has 1 tensors, expected 3"));
}

TEST(UpdateValidator, TheFirstRejectionSticks) {
  const ModelState base = Reference();
  UpdateValidator validator("robot-7", base, kLimits);
  NamedTensor poisoned = base.tensors[0];
  poisoned.values[1] = kNan;
  const Status first = validator.AddTensor(poisoned, base.tensors[0].values);
  ASSERT_FALSE(first.ok());
  EXPECT_EQ(validator.AddTensor(base.tensors[1], base.tensors[1].values), first);
  EXPECT_EQ(validator.CheckTensorCount(3), first);
  EXPECT_EQ(validator.Finish(), first);
}

// The model a delta makes on `base`, as proto::ApplyDelta computes it (float sums).
ModelState Applied(const ModelState& base, const ModelState& delta) {
  ModelState m = base;
  for (size_t t = 0; t < m.tensors.size(); ++t) {
    for (size_t i = 0; i < m.tensors[t].values.size(); ++i) {
      m.tensors[t].values[i] = base.tensors[t].values[i] + delta.tensors[t].values[i];
    }
  }
  return m;
}

TEST(UpdateValidator, ADeltaIsCheckedAsTheModelItMakesOnItsBase) {
  const ModelState base = Reference();
  ModelState huge_base = Reference();
  huge_base.tensors[2].values[0] = 3e38f;
  struct DeltaCase {
    const char* name;
    const ModelState& base;
    float step;
    float last_value;  // The delta's value for head.bias.
    bool ok;
  };
  const DeltaCase cases[] = {
      {"small step", base, 0.01f, 0.01f, true},
      {"step over the delta bound", base, 0.5f, 0.5f, false},
      {"NaN in the delta", base, 0.01f, kNan, false},
      {"finite delta that overflows its base to inf", huge_base, 0.0f, 3e38f, false},
      {"model over the L2 bound", huge_base, 0.0f, 0.0f, false},
  };
  for (const DeltaCase& c : cases) {
    ModelState delta = Filled(base, c.step);
    delta.tensors[2].values[0] = c.last_value;
    UpdateValidator validator("robot-7", c.base, kLimits);
    Status streamed;
    for (size_t i = 0; i < delta.tensors.size() && streamed.ok(); ++i) {
      streamed = validator.AddDelta(delta.tensors[i], c.base.tensors[i].values);
    }
    if (streamed.ok()) streamed = validator.Finish();
    const Status whole = ValidateUpdate("robot-7", Applied(c.base, delta), 700, c.base, kLimits);
    EXPECT_EQ(streamed.ok(), c.ok) << c.name << ": " << streamed;
    EXPECT_EQ(streamed, whole) << c.name;
  }
}

// The sums run in interleaved lanes with a tail: a value that is not finite is named by
// its index wherever it sits, in a full group of lanes or in the tail.
TEST(UpdateValidator, NamesTheIndexOfANonFiniteValueAtEveryPosition) {
  ModelState layout;
  layout.tensors.push_back({"fc.weight", {37}, std::vector<float>(37, 0.01f), true});
  for (size_t at = 0; at < 37; ++at) {
    for (const float bad : {kNan, kInf, -kInf}) {
      ModelState update = layout;
      update.tensors[0].values[at] = bad;
      UpdateValidator validator("robot-7", layout, kLimits);
      const Status s = validator.AddTensor(update.tensors[0], layout.tensors[0].values);
      EXPECT_THAT(s.message(), HasSubstr(fmt::format("tensor 'fc.weight' value {} is ", at)))
          << at << " " << bad;
    }
  }
}

TEST(UpdateValidator, WithoutABaseNoDeltaNormIsSummed) {
  const ModelState base = Reference();
  UpdateValidator validator("robot-7", base, kLimits);
  for (const NamedTensor& t : Stepped(base, 5.0f).tensors) {  // ||step|| = 15 > 1.
    ASSERT_TRUE(validator.AddTensor(t, {}).ok());
  }
  EXPECT_TRUE(validator.Finish().ok());
}

}  // namespace
}  // namespace fedec::fl
