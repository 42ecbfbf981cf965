#include "robot/nav/wayfast_predictor.h"

#include <cmath>

#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "tools/sim/renderer.h"
#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

NavModel Untrained(const std::string& preset) {
  StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel(preset, 9);
  CHECK(m.ok());
  StatusOr<NavModel> nav = NavModelFromState((*m)->ToModelState());
  CHECK(nav.ok()) << nav.status().ToString();
  return std::move(*nav);
}

// A rendered view of the forest, as the camera interface carries it.
CameraFrame Frame(int height, int width) {
  sim::Rng rng(4);
  const auto world = sim::BuildWorld(sim::Environment::kForest, rng);
  sim::CameraSpec spec;
  spec.height = height;
  spec.width = width;
  const sim::Frame f = sim::Render(*world, sim::Camera(spec), {0, 0, 0.3f}, rng);
  return CameraFrame{f.color, f.depth};
}

void ExpectProbabilities(const std::vector<float>& mu) {
  for (float m : mu) {
    ASSERT_TRUE(std::isfinite(m));
    ASSERT_GT(m, 0.0f);
    ASSERT_LT(m, 1.0f);
  }
}

TEST(WayfastPredictor, PredictsOneValueInZeroOnePerPixelOfTheFrame) {
  NavModel model = Untrained("wayfast-lite");
  WayfastPredictor predictor(&model);
  const CameraFrame f = Frame(96, 128);
  StatusOr<std::vector<float>> mu = predictor.Predict(f);
  ASSERT_TRUE(mu.ok()) << mu.status();
  EXPECT_EQ(mu->size(), 96u * 128u);
  ExpectProbabilities(*mu);
  // Evaluation mode and no augmentation: the same frame gives the same prediction.
  StatusOr<std::vector<float>> again = predictor.Predict(f);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*mu, *again);
}

TEST(WayfastPredictor, AFrameOfAnotherSizeIsResizedInAndOut) {
  NavModel model = Untrained("wayfast-lite");
  WayfastPredictor predictor(&model);
  StatusOr<std::vector<float>> mu = predictor.Predict(Frame(48, 80));
  ASSERT_TRUE(mu.ok()) << mu.status();
  EXPECT_EQ(mu->size(), 48u * 80u);
  ExpectProbabilities(*mu);
}

TEST(WayfastPredictor, MatchesTheModelOnTheTrainersPreprocessing) {
  NavModel model = Untrained("wayfast-lite");
  WayfastPredictor predictor(&model);
  const CameraFrame f = Frame(96, 128);
  StatusOr<std::vector<float>> mu = predictor.Predict(f);
  ASSERT_TRUE(mu.ok());
  data::Sample s;
  s.color = f.color;
  s.depth = f.depth;
  s.path = cv::Mat::zeros(f.color.size(), CV_8UC1);
  s.mu = cv::Mat::zeros(f.color.size(), CV_8UC1);
  models::Batch batch;
  ASSERT_TRUE(models::BatchBuilder(model.preset).Build({s}, nullptr, &batch).ok());
  NavModel reference = Untrained("wayfast-lite");
  const models::Tensor& out = reference.model->Forward(batch);
  ASSERT_EQ(out.size(), static_cast<int64_t>(mu->size()));
  // Exact on every CPU: Predict runs the same builder and forward on this frame and copies out.
  for (int64_t i = 0; i < out.size(); i += 97) EXPECT_FLOAT_EQ(out[i], (*mu)[static_cast<size_t>(i)]);
}

TEST(WayfastPredictor, AFrameWithoutDepthIsAnError) {
  NavModel model = Untrained("wayfast-lite");
  WayfastPredictor predictor(&model);
  CameraFrame f = Frame(96, 128);
  f.depth = cv::Mat();
  EXPECT_EQ(predictor.Predict(f).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fedec::robot::nav
