#include "common/models/batch_builder.h"

#include <algorithm>
#include <string>

#include "opencv2/imgproc.hpp"

namespace fedec::models {
namespace {

constexpr float kMean[3] = {0.485f, 0.456f, 0.406f};
constexpr float kStd[3] = {0.229f, 0.224f, 0.225f};
constexpr float kDepthMeanM = 3.5235f;
constexpr float kDepthStdM = 10.6645f;

Status Bad(int index, const std::string& what) {
  return Status(StatusCode::kInvalidArgument,
                "building a batch: sample " + std::to_string(index) + ": " + what);
}

Status CheckMat(const cv::Mat& m, int type, int index, const char* name) {
  if (m.empty()) return Bad(index, std::string(name) + " image is empty");
  if (m.type() != type) {
    return Bad(index, std::string(name) + " has OpenCV type " + std::to_string(m.type()) +
                          ", expected " + std::to_string(type));
  }
  return OkStatus();
}

cv::Mat Fit(const cv::Mat& m, int h, int w, int interpolation) {
  if (m.rows == h && m.cols == w) return m;
  cv::Mat out;
  cv::resize(m, out, cv::Size(w, h), 0, 0, interpolation);
  return out;
}

// ColorJitter on an RGB CV_32FC3 image in [0, 1].
void Jitter(float amount, nn::Rng* rng, cv::Mat* rgb) {
  const float brightness = rng->Uniform(1 - amount, 1 + amount);
  const float contrast = rng->Uniform(1 - amount, 1 + amount);
  const float saturation = rng->Uniform(1 - amount, 1 + amount);
  const float hue = rng->Uniform(-amount, amount);
  *rgb *= brightness;
  cv::min(*rgb, 1.0, *rgb);
  cv::Mat gray;
  cv::cvtColor(*rgb, gray, cv::COLOR_RGB2GRAY);
  const float mean_gray = static_cast<float>(cv::mean(gray)[0]);
  // convertTo applies the offset to every channel; a MatExpr `Mat + double` is one of
  // the forms OpenCV warns may later reach the first channel only.
  rgb->convertTo(*rgb, -1, contrast, (1 - contrast) * mean_gray);
  cv::max(cv::min(*rgb, 1.0), 0.0, *rgb);
  cv::cvtColor(*rgb, gray, cv::COLOR_RGB2GRAY);
  cv::Mat gray3;
  cv::cvtColor(gray, gray3, cv::COLOR_GRAY2RGB);
  *rgb = *rgb * saturation + gray3 * (1 - saturation);
  cv::max(cv::min(*rgb, 1.0), 0.0, *rgb);
  cv::Mat hsv;
  cv::cvtColor(*rgb, hsv, cv::COLOR_RGB2HSV);  // H in degrees [0, 360).
  for (int r = 0; r < hsv.rows; ++r) {
    cv::Vec3f* p = hsv.ptr<cv::Vec3f>(r);
    for (int c = 0; c < hsv.cols; ++c) {
      float h = p[c][0] + hue * 360.0f;
      h -= 360.0f * std::floor(h / 360.0f);
      p[c][0] = h;
    }
  }
  cv::cvtColor(hsv, *rgb, cv::COLOR_HSV2RGB);
}

// BGR 8-bit -> RGB float in [0, 1], resized, jittered and flipped as asked.
cv::Mat ColourToRgb(const cv::Mat& bgr, int h, int w, float jitter, bool flip, nn::Rng* rng) {
  cv::Mat rgb;
  cv::cvtColor(Fit(bgr, h, w, cv::INTER_LINEAR), rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255.0);
  if (rng != nullptr && jitter > 0) Jitter(jitter, rng, &rgb);
  if (flip) cv::flip(rgb, rgb, 1);
  return rgb;
}

// Writes plane c of an RGB float image as (x * scale + shift[c]) into dst.
void WritePlanes(const cv::Mat& rgb, const float scale[3], const float shift[3], float* dst) {
  const long hw = static_cast<long>(rgb.rows) * rgb.cols;
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3f* p = rgb.ptr<cv::Vec3f>(r);
    for (int col = 0; col < rgb.cols; ++col) {
      const long j = static_cast<long>(r) * rgb.cols + col;
      for (int c = 0; c < 3; ++c) dst[c * hw + j] = p[col][c] * scale[c] + shift[c];
    }
  }
}

}  // namespace

BatchBuilder::BatchBuilder(PresetInfo preset, AugmentOptions augment,
                           CollisionWeighting weighting)
    : preset_(std::move(preset)), weighting_(weighting), augment_(augment) {}

void BatchBuilder::BalanceCollisions(Batch* batch) const {
  double positives = 0, negatives = 0;
  for (int64_t k = 0; k < batch->mask.size(); ++k) {
    if (batch->mask[k] > 0) (batch->label[k] > 0.5f ? positives : negatives) += 1;
  }
  if (positives == 0 || negatives == 0) return;
  const double kept = positives + negatives;
  const float w_pos = static_cast<float>(kept / (2 * positives));
  const float w_neg = static_cast<float>(kept / (2 * negatives));
  for (int64_t k = 0; k < batch->mask.size(); ++k) {
    batch->mask[k] *= batch->label[k] > 0.5f ? w_pos : w_neg;
  }
}

Status BatchBuilder::Build(const std::vector<data::Sample>& samples, nn::Rng* rng,
                           Batch* batch) const {
  CHECK(!samples.empty());
  const int n = static_cast<int>(samples.size()), h = preset_.height, w = preset_.width;
  batch->image.Resize({n, 3, h, w});
  if (preset_.kind == ModelKind::kWayfast) {
    batch->depth.Resize({n, 1, h, w});
    batch->label.Resize({n, 1, h, w});
    batch->mask.Resize({n, 1, h, w});
  } else {
    batch->actions.Resize({n, preset_.horizon, 2});
    batch->label.Resize({n, preset_.horizon});
    batch->mask.Resize({n, preset_.horizon});
  }
  for (int i = 0; i < n; ++i) {
    Status s = preset_.kind == ModelKind::kWayfast ? AddWayfast(samples[static_cast<size_t>(i)], i, rng, batch)
                                                   : AddBadgr(samples[static_cast<size_t>(i)], i, rng, batch);
    if (!s.ok()) return s;
  }
  if (preset_.kind == ModelKind::kBadgr && weighting_ == CollisionWeighting::kBalanced) {
    BalanceCollisions(batch);
  }
  return OkStatus();
}

Status BatchBuilder::AddWayfast(const data::Sample& s, int index, nn::Rng* rng,
                                Batch* batch) const {
  for (Status st : {CheckMat(s.color, CV_8UC3, index, "color"),
                    CheckMat(s.depth, CV_16UC1, index, "depth"),
                    CheckMat(s.path, CV_8UC1, index, "path"), CheckMat(s.mu, CV_8UC1, index, "mu")}) {
    if (!st.ok()) return st;
  }
  const int h = preset_.height, w = preset_.width;
  const long hw = static_cast<long>(h) * w;
  const bool flip = rng != nullptr && augment_.flip_probability > 0 &&
                    rng->Uniform() < augment_.flip_probability;
  cv::Mat rgb = ColourToRgb(s.color, h, w, augment_.color_jitter, flip, rng);
  const float scale[3] = {1 / kStd[0], 1 / kStd[1], 1 / kStd[2]};
  const float shift[3] = {-kMean[0] / kStd[0], -kMean[1] / kStd[1], -kMean[2] / kStd[2]};
  WritePlanes(rgb, scale, shift, batch->image.data() + index * 3 * hw);
  cv::Mat depth = Fit(s.depth, h, w, cv::INTER_NEAREST);
  cv::Mat path = Fit(s.path, h, w, cv::INTER_NEAREST);
  cv::Mat mu = Fit(s.mu, h, w, cv::INTER_NEAREST);
  float* d = batch->depth.data() + index * hw;
  float* label = batch->label.data() + index * hw;
  float* mask = batch->mask.data() + index * hw;
  for (int r = 0; r < h; ++r) {
    const uint16_t* dr = depth.ptr<uint16_t>(r);
    const uint8_t* pr = path.ptr<uint8_t>(r);
    const uint8_t* mr = mu.ptr<uint8_t>(r);
    for (int c = 0; c < w; ++c) {
      const int src = flip ? w - 1 - c : c;
      const long j = static_cast<long>(r) * w + c;
      d[j] = (static_cast<float>(dr[src]) / 1000.0f - kDepthMeanM) / kDepthStdM;
      mask[j] = pr[src] > 127 ? 1.0f : 0.0f;
      label[j] = static_cast<float>(mr[src]) / 255.0f;
    }
  }
  return OkStatus();
}

std::array<float, 2> NormalizedBadgrAction(const std::array<float, 2>& action) {
  return {std::clamp((action[0] - 1.0f) / 0.25f, -1.0f, 1.0f), std::clamp(action[1], -1.0f, 1.0f)};
}

Status BatchBuilder::AddBadgr(const data::Sample& s, int index, nn::Rng* rng,
                              Batch* batch) const {
  Status st = CheckMat(s.color, CV_8UC3, index, "color");
  if (!st.ok()) return st;
  const int horizon = preset_.horizon;
  if (static_cast<int>(s.actions.size()) != horizon ||
      static_cast<int>(s.collision.size()) != horizon ||
      static_cast<int>(s.done.size()) != horizon) {
    return Bad(index, "has " + std::to_string(s.actions.size()) + " actions, " +
                          std::to_string(s.collision.size()) + " collision and " +
                          std::to_string(s.done.size()) + " done labels; " + preset_.name +
                          " needs " + std::to_string(horizon) + " of each");
  }
  const int h = preset_.height, w = preset_.width;
  const long hw = static_cast<long>(h) * w;
  cv::Mat rgb = ColourToRgb(s.color, h, w, augment_.color_jitter, /*flip=*/false, rng);
  const float scale[3] = {2, 2, 2}, shift[3] = {-1, -1, -1};
  WritePlanes(rgb, scale, shift, batch->image.data() + index * 3 * hw);
  for (int t = 0; t < horizon; ++t) {
    const auto& a = s.actions[static_cast<size_t>(t)];
    const long k = static_cast<long>(index) * horizon + t;
    const std::array<float, 2> normalized = NormalizedBadgrAction(a);
    batch->actions[2 * k] = normalized[0];
    batch->actions[2 * k + 1] = normalized[1];
    batch->label[k] = s.collision[static_cast<size_t>(t)] ? 1.0f : 0.0f;
    batch->mask[k] = s.done[static_cast<size_t>(t)] ? 0.0f : 1.0f;
  }
  return OkStatus();
}

}  // namespace fedec::models
