#include "robot/nav/wayfast_predictor.h"

#include "common/base/check.h"
#include "opencv2/imgproc.hpp"

namespace fedec::robot::nav {

WayfastPredictor::WayfastPredictor(NavModel* model)
    : model_(model), builder_(model->preset), samples_(1) {
  CHECK(model_->model != nullptr);
  CHECK(model_->preset.kind == models::ModelKind::kWayfast) << model_->preset.name;
}

StatusOr<std::vector<float>> WayfastPredictor::Predict(const CameraFrame& frame) {
  if (frame.color.empty() || frame.depth.empty() || frame.color.size() != frame.depth.size()) {
    return InvalidArgumentError("predicting traversability: the frame needs colour and depth "
                                "images of one size");
  }
  data::Sample& s = samples_[0];
  s.color = frame.color;
  s.depth = frame.depth;
  // The builder reads labels too; the predictor has none.
  if (s.path.size() != frame.color.size()) {
    s.path = cv::Mat::zeros(frame.color.size(), CV_8UC1);
    s.mu = cv::Mat::zeros(frame.color.size(), CV_8UC1);
  }
  Status built = builder_.Build(samples_, /*rng=*/nullptr, &batch_);
  if (!built.ok()) return built.WithContext("predicting traversability");
  const models::Tensor& out = model_->model->Forward(batch_);
  const int h = model_->preset.height, w = model_->preset.width;
  CHECK_EQ(out.size(), static_cast<int64_t>(h) * w);
  cv::Mat mu(h, w, CV_32FC1, const_cast<float*>(out.data()));
  if (h != frame.color.rows || w != frame.color.cols) {
    cv::Mat resized;
    cv::resize(mu, resized, frame.color.size(), 0, 0, cv::INTER_LINEAR);
    mu = resized;
  }
  std::vector<float> result(static_cast<size_t>(mu.rows) * mu.cols);
  for (int r = 0; r < mu.rows; ++r) {
    const float* row = mu.ptr<float>(r);
    std::copy(row, row + mu.cols, result.begin() + static_cast<long>(r) * mu.cols);
  }
  return result;
}

}  // namespace fedec::robot::nav
