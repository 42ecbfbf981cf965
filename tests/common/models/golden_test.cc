// Golden forward outputs, gradients and one Adam step of the lite presets against the
// PyTorch peer (tests/data/nn/make_golden.py).
#include <array>
#include <cmath>

#include "common/base/files.h"
#include "common/models/presets.h"
#include "common/nn/optimizer.h"
#include "common/nn/random.h"
#include "common/nn/safetensors.h"
#include "common/nn/losses.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/common/models/golden_weights.h"

namespace fedec::models {
namespace {

struct Golden {
  std::string bytes;  // Owns what the entries point into.
  nn::SafetensorsFile file;
  Tensor Get(const std::string& name) const {
    for (const nn::SafetensorsEntry& e : file.entries) {
      if (e.name != name) continue;
      nn::Shape shape(e.shape.begin(), e.shape.end());
      Tensor t(shape);
      std::vector<float> v = nn::SafetensorsFloats(e);
      std::copy(v.begin(), v.end(), t.data());
      return t;
    }
    ADD_FAILURE() << "golden file has no " << name;
    return Tensor();
  }
};

Golden Load(const std::string& preset) {
  std::string file = preset;
  std::replace(file.begin(), file.end(), '-', '_');
  Golden g;
  StatusOr<std::string> bytes =
      base::ReadFile(std::string(FEDEC_SOURCE_DIR) + "/tests/data/nn/golden_" + file + ".safetensors");
  CHECK_OK(bytes.status());
  g.bytes = std::move(*bytes);
  StatusOr<nn::SafetensorsFile> parsed = nn::ParseSafetensors(g.bytes);
  CHECK_OK(parsed.status());
  g.file = std::move(*parsed);
  return g;
}

// make_golden.py's per-batch weights: 1 - the bin's share of the batch's path pixels.
std::vector<float> OneMinusShareWeights(const Batch& batch) {
  std::array<double, nn::kWayfastBins> counts{};
  nn::CountWayfastPathBins(batch.label, batch.mask, &counts);
  double total = 0;
  for (double c : counts) total += c;
  std::vector<float> w;
  for (double c : counts) w.push_back(total > 0 ? static_cast<float>(1.0 - c / total) : 1.0f);
  return w;
}

Batch Inputs(const Golden& g, bool wayfast) {
  Batch b;
  if (wayfast) {
    b.image = g.Get("rgb");
    b.depth = g.Get("depth");
    b.label = g.Get("mu");
    b.mask = g.Get("path");
  } else {
    b.image = g.Get("image");
    b.actions = g.Get("actions");
    b.label = g.Get("label");
    b.mask = g.Get("mask");
  }
  return b;
}

void ExpectNear(const Tensor& got, const Tensor& want, double tol, const char* what) {
  ASSERT_EQ(got.shape(), want.shape()) << what;
  double max_err = 0.0;
  for (int64_t i = 0; i < got.size(); ++i) {
    max_err = std::max(max_err, static_cast<double>(std::fabs(got[i] - want[i])));
  }
  EXPECT_LE(max_err, tol) << what << ": max abs error " << max_err;
}

class GoldenTest : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenTest, StateLayoutEqualsThePeersStateDict) {
  const Golden g = Load(GetParam());
  StatusOr<std::unique_ptr<Model>> m = MakeModel(GetParam());
  ASSERT_TRUE(m.ok());
  const tensor::ModelState state = (*m)->ToModelState();
  const nlohmann::json layout = nlohmann::json::parse(g.file.metadata.at("layout"));
  size_t k = 0;
  for (const auto& entry : layout) {
    const std::string name = entry[0];
    if (entry[2] == "I64") {
      EXPECT_NE(name.find("num_batches_tracked"), std::string::npos) << name;
      continue;
    }
    ASSERT_LT(k, state.tensors.size());
    EXPECT_EQ(state.tensors[k].name, name);
    EXPECT_EQ(state.tensors[k].shape, entry[1].get<std::vector<int64_t>>()) << name;
    ++k;
  }
  EXPECT_EQ(k, state.tensors.size());
}

TEST_P(GoldenTest, ForwardGradientsAndOneAdamStepMatchPytorch) {
  const std::string preset = GetParam();
  const bool wayfast = preset.rfind("wayfast", 0) == 0;
  const Golden g = Load(preset);
  StatusOr<std::unique_ptr<Model>> made = MakeModel(preset);
  ASSERT_TRUE(made.ok());
  Model& model = **made;
  tensor::ModelState state = model.ToModelState();
  testing::FillGoldenWeights(&state);
  ASSERT_TRUE(model.LoadModelState(state).ok());
  const Batch batch = Inputs(g, wayfast);

  if (wayfast) {
    // tests/data/nn/make_golden.py's wayfast_loss weighs each mu bin by 1 - its share of
    // the batch's path pixels; the golden file checks the network's arithmetic under
    // given weights, so the model gets those weights (fedec's own come from a training
    // set: Trainer::Train, nn::WayfastBinWeightsFromCounts).
    ASSERT_TRUE(model.SetLossWeights(OneMinusShareWeights(batch)).ok());
  }
  model.SetTraining(true);
  model.ZeroGrad();
  const Tensor& out = model.Forward(batch);
  ExpectNear(out, g.Get("output"), wayfast ? 2e-4 : 1e-4, "train-mode output");
  Tensor grad;
  const float loss = model.Loss(batch, out, &grad);
  EXPECT_NEAR(loss, g.Get("loss")[0], 1e-5 + 1e-4 * std::fabs(loss));
  model.Backward(grad);

  const Tensor want_proj = g.Get("grad_proj"), want_abs = g.Get("grad_abs");
  int k = 0, p = 0;
  for (const nn::Parameter* t : model.tensors()) {
    if (t->is_parameter) {
      double proj = 0.0, abs_sum = 0.0;
      for (int64_t i = 0; i < t->grad.size(); ++i) {
        proj += static_cast<double>(t->grad[i]) * nn::HashUniform(5000 + k, i);
        abs_sum += std::fabs(t->grad[i]);
      }
      const double scale = std::max(1e-6, static_cast<double>(want_abs[p]));
      EXPECT_NEAR(abs_sum, want_abs[p], 2e-3 * scale) << t->name;
      EXPECT_NEAR(proj, want_proj[p], 2e-3 * scale) << t->name;
      ++p;
    }
    ++k;
  }
  EXPECT_EQ(p, want_proj.size());

  nn::Adam adam(model.parameters(), {.lr = 1e-3f, .weight_decay = 1e-5f});
  adam.Step();
  model.SetTraining(false);
  ExpectNear(model.Forward(batch), g.Get("output_after_step"), wayfast ? 2e-3 : 1e-3,
             "eval-mode output after one Adam step");
}

TEST_P(GoldenTest, SafetensorsExportImportKeepsTheOutputs) {
  const std::string preset = GetParam();
  const Golden g = Load(preset);
  StatusOr<std::unique_ptr<Model>> a = MakeModel(preset, 1), b = MakeModel(preset, 2);
  ASSERT_TRUE(a.ok() && b.ok());
  const std::string file = nn::WriteSafetensors((*a)->ToModelState(), {{"preset", preset}});
  tensor::ModelState state = (*b)->ToModelState();
  ASSERT_TRUE(nn::ImportSafetensors(file, &state).ok());
  ASSERT_TRUE((*b)->LoadModelState(state).ok());
  const Batch batch = Inputs(g, preset.rfind("wayfast", 0) == 0);
  (*a)->SetTraining(false);
  (*b)->SetTraining(false);
  Tensor ya;
  ya.CopyFrom((*a)->Forward(batch));
  const Tensor& yb = (*b)->Forward(batch);
  // Exact on every CPU: the import is lossless, and both models run the same forward on one batch.
  for (int64_t i = 0; i < ya.size(); ++i) ASSERT_EQ(ya[i], yb[i]);
  // Leaves the golden-weight model's file in the build tree, for
  // `make_golden.py --check-export FILE --preset P` (torch load_state_dict strict=True).
  tensor::ModelState golden = (*a)->ToModelState();
  testing::FillGoldenWeights(&golden);
  ASSERT_TRUE((*a)->LoadModelState(golden).ok());
  double sum = 0.0;
  const Tensor& y = (*a)->Forward(batch);
  for (int64_t i = 0; i < y.size(); ++i) sum += y[i];
  const std::string path = std::string(FEDEC_BINARY_DIR) + "/nn_export_" + preset + ".safetensors";
  ASSERT_TRUE(base::WriteFileAtomically(path, nn::WriteSafetensors(golden)).ok());
  std::printf("%s: eval output sum %.6f\n", path.c_str(), sum);
}

INSTANTIATE_TEST_SUITE_P(Lite, GoldenTest, ::testing::Values("wayfast-lite", "badgr-lite"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string s = info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

TEST(ModelState, LoadRejectsAnotherPresetsLayoutAndLeavesTheModelUnchanged) {
  StatusOr<std::unique_ptr<Model>> a = MakeModel("badgr-lite"), b = MakeModel("badgr");
  ASSERT_TRUE(a.ok() && b.ok());
  const tensor::ModelState before = (*a)->ToModelState();
  Status s = (*a)->LoadModelState((*b)->ToModelState());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("img.0.weight"), std::string::npos) << s;
  // Exact on every CPU: the refused load wrote nothing, so the state is a copy of before.
  EXPECT_EQ((*a)->ToModelState(), before);
}

}  // namespace
}  // namespace fedec::models
