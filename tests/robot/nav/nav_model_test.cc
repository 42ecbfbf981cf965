#include "robot/nav/nav_model.h"

#include <cmath>
#include <filesystem>
#include <functional>

#include "gtest/gtest.h"
#include "proto_bin/blob_file.h"

namespace fedec::robot::nav {
namespace {

tensor::ModelState StateOf(const std::string& preset, uint64_t seed) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel(preset, seed);
  CHECK(m.ok()) << m.status().ToString();
  return (*m)->ToModelState();
}

TEST(InferPreset, EveryPresetIsRecognisedFromItsLayout) {
  for (const models::PresetInfo& p : models::AllPresets()) {
    StatusOr<models::PresetInfo> inferred = InferPreset(StateOf(p.name, 5));
    ASSERT_TRUE(inferred.ok()) << p.name << ": " << inferred.status();
    EXPECT_EQ(inferred->name, p.name);
    EXPECT_EQ(inferred->kind, p.kind);
  }
}

TEST(InferPreset, LayoutsOfNoPresetAreRejectedWithTheDifferences) {
  struct Case {
    const char* what;
    std::function<void(tensor::ModelState*)> change;
  };
  const std::vector<Case> cases = {
      {"a tensor missing", [](tensor::ModelState* s) { s->tensors.pop_back(); }},
      {"a tensor extra", [](tensor::ModelState* s) { s->tensors.push_back(s->tensors.back()); }},
      {"a tensor renamed", [](tensor::ModelState* s) { s->tensors[0].name = "renamed"; }},
      {"a shape changed",
       [](tensor::ModelState* s) {
         s->tensors[0].shape[0] += 1;
         s->tensors[0].values.resize(
             static_cast<size_t>(tensor::ShapeElements(s->tensors[0].shape)));
       }},
      {"two tensors swapped",
       [](tensor::ModelState* s) { std::swap(s->tensors[0], s->tensors[1]); }},
      {"empty", [](tensor::ModelState* s) { s->tensors.clear(); }},
  };
  for (const char* preset : {"wayfast-lite", "badgr-lite"}) {
    for (const Case& c : cases) {
      tensor::ModelState s = StateOf(preset, 1);
      c.change(&s);
      StatusOr<models::PresetInfo> inferred = InferPreset(s);
      ASSERT_FALSE(inferred.ok()) << preset << ", " << c.what;
      EXPECT_EQ(inferred.status().code(), StatusCode::kNotFound) << c.what;
      EXPECT_NE(inferred.status().message().find("badgr-lite:"), std::string::npos) << c.what;
    }
  }
}

class NavModelFile : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const {
    return (std::filesystem::path(::testing::TempDir()) / ("nav_model_test_" + name)).string();
  }
};

TEST_F(NavModelFile, LoadsTheWeightsOfABlobAndInfersItsPreset) {
  const tensor::ModelState state = StateOf("badgr-lite", 42);
  const std::string path = Path("badgr.blob");
  ASSERT_TRUE(proto::WriteBlobFile(path, state).ok());
  StatusOr<NavModel> m = LoadNavModel(path);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->preset.name, "badgr-lite");
  // Exact on every CPU: the fp32 blob is lossless, and loading copies the weights.
  EXPECT_EQ(m->model->ToModelState(), state);
  // Not the weights of a fresh model of the same preset.
  EXPECT_NE(m->model->ToModelState(), StateOf("badgr-lite", 0));
}

TEST_F(NavModelFile, AGivenPresetIsCheckedAgainstTheFile) {
  const std::string path = Path("wayfast_lite.blob");
  ASSERT_TRUE(proto::WriteBlobFile(path, StateOf("wayfast-lite", 1)).ok());
  EXPECT_TRUE(LoadNavModel(path, "wayfast-lite").ok());
  StatusOr<NavModel> wrong = LoadNavModel(path, "badgr-lite");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find(path), std::string::npos) << wrong.status();
  EXPECT_EQ(LoadNavModel(path, "no-such-preset").status().code(), StatusCode::kNotFound);
}

TEST_F(NavModelFile, MissingFilesAndNonFiniteWeightsAreErrorsNamingTheFile) {
  StatusOr<NavModel> missing = LoadNavModel(Path("does_not_exist.blob"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("does_not_exist.blob"), std::string::npos);

  tensor::ModelState state = StateOf("badgr-lite", 1);
  state.tensors[3].values[7] = std::nanf("");
  const std::string path = Path("nan.blob");
  ASSERT_TRUE(proto::WriteBlobFile(path, state).ok());
  StatusOr<NavModel> nan = LoadNavModel(path);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.status().message().find("nan.blob"), std::string::npos) << nan.status();
}

}  // namespace
}  // namespace fedec::robot::nav
