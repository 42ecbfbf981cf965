#include "common/embed/imagestats_embedder.h"

#include <algorithm>
#include <cmath>

#include "fmt/format.h"
#include "opencv2/imgproc.hpp"

namespace fedec::embed {
namespace {

constexpr float kPi = static_cast<float>(CV_PI);

void NormaliseInto(std::vector<float> group, float weight, std::vector<float>* out) {
  double n = 0;
  for (float x : group) n += double{x} * x;
  const float scale = n > 0 ? weight / static_cast<float>(std::sqrt(n)) : 0.0f;
  for (float x : group) out->push_back(x * scale);
}

int Third(int row, int rows) { return std::min(2, 3 * row / rows); }

std::vector<float> ColourGroup(const cv::Mat& hsv) {
  std::vector<float> h(16, 0.0f);
  for (int r = 0; r < hsv.rows; ++r) {
    for (int c = 0; c < hsv.cols; ++c) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(r, c);  // H in [0, 180).
      const float s = p[1] / 255.0f, v = p[2] / 255.0f;
      h[std::min(11, p[0] * 12 / 180)] += s * v;
      h[12 + std::min(3, p[2] * 4 / 256)] += (1.0f - s);
    }
  }
  return h;
}

std::vector<float> LayoutGroup(const cv::Mat& bgr) {
  std::vector<float> out;
  for (int t = 0; t < 3; ++t) {
    const int r0 = t * bgr.rows / 3, r1 = (t + 1) * bgr.rows / 3;
    cv::Scalar mean, stddev;
    cv::meanStdDev(bgr.rowRange(r0, std::max(r1, r0 + 1)), mean, stddev);
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(mean[k] / 255.0));
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(stddev[k] / 255.0));
  }
  return out;
}

std::vector<float> TextureGroup(const cv::Mat& grey) {
  cv::Mat gx, gy, lap;
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  cv::Laplacian(grey, lap, CV_32F);
  std::vector<float> out(16, 0.0f);
  float counts[3] = {0, 0, 0};
  for (int r = 0; r < grey.rows; ++r) {
    const int t = Third(r, grey.rows);
    for (int c = 0; c < grey.cols; ++c) {
      const float x = gx.at<float>(r, c), y = gy.at<float>(r, c);
      const float mag = std::sqrt(x * x + y * y);
      out[t] += mag;
      out[3 + t] += std::abs(lap.at<float>(r, c));
      float angle = std::atan2(y, x);  // Orientation modulo pi, 8 bins.
      if (angle < 0) angle += kPi;
      out[6 + std::min(7, static_cast<int>(angle / kPi * 8))] += mag;
      counts[t] += 1;
    }
  }
  for (int t = 0; t < 3; ++t) {
    out[t] /= std::max(counts[t], 1.0f);
    out[3 + t] /= std::max(counts[t], 1.0f);
  }
  const float total = std::max(counts[0] + counts[1] + counts[2], 1.0f);
  for (int k = 6; k < 14; ++k) out[k] /= total;
  cv::Mat blur3, blur9;
  cv::blur(grey, blur3, cv::Size(3, 3));
  cv::blur(grey, blur9, cv::Size(9, 9));
  out[14] = static_cast<float>(cv::norm(grey, blur3, cv::NORM_L1) / total);
  out[15] = static_cast<float>(cv::norm(blur3, blur9, cv::NORM_L1) / total);
  return out;
}

std::vector<float> DepthGroup(const cv::Mat& depth_mm) {
  std::vector<float> out(15, 0.0f);
  const float lo = std::log(0.25f), hi = std::log(20.0f);
  float third_sum[3] = {0, 0, 0}, third_n[3] = {0, 0, 0};
  float grad = 0;
  int grad_n = 0, n = 0;
  for (int r = 0; r < depth_mm.rows; ++r) {
    const int t = Third(r, depth_mm.rows);
    for (int c = 0; c < depth_mm.cols; ++c) {
      ++n;
      const uint16_t d = depth_mm.at<uint16_t>(r, c);
      if (d == 0) {
        out[10] += 1;
        continue;
      }
      const float l = std::clamp(std::log(d / 1000.0f), lo, hi);
      out[std::min(9, static_cast<int>((l - lo) / (hi - lo) * 10))] += 1;
      third_sum[t] += (l - lo) / (hi - lo);
      third_n[t] += 1;
      if (c + 1 < depth_mm.cols && depth_mm.at<uint16_t>(r, c + 1) != 0) {
        grad += std::abs(std::log(depth_mm.at<uint16_t>(r, c + 1) / 1000.0f) - l);
        ++grad_n;
      }
    }
  }
  for (int k = 0; k <= 10; ++k) out[k] /= std::max(n, 1);
  for (int t = 0; t < 3; ++t) out[11 + t] = third_n[t] > 0 ? third_sum[t] / third_n[t] : 1.0f;
  out[14] = grad_n > 0 ? grad / grad_n : 0.0f;
  return out;
}

}  // namespace

StatusOr<std::vector<float>> ImageStatsEmbedder::Embed(const data::Sample& s) {
  if (s.color.type() != CV_8UC3 || s.color.empty()) {
    return InvalidArgumentError(
        fmt::format("imagestats: colour image must be 8-bit BGR, got type {} of {}x{}",
                    s.color.type(), s.color.rows, s.color.cols));
  }
  if (s.depth.type() != CV_16UC1 || s.depth.size() != s.color.size()) {
    return InvalidArgumentError(
        fmt::format("imagestats: depth must be 16-bit {}x{}, got type {} of {}x{}", s.color.rows,
                    s.color.cols, s.depth.type(), s.depth.rows, s.depth.cols));
  }
  cv::Mat hsv, grey;
  cv::cvtColor(s.color, hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(s.color, grey, cv::COLOR_BGR2GRAY);
  std::vector<float> v;
  v.reserve(kDim);
  NormaliseInto(ColourGroup(hsv), 1.0f, &v);
  NormaliseInto(LayoutGroup(s.color), 1.0f, &v);
  NormaliseInto(TextureGroup(grey), 0.8f, &v);
  NormaliseInto(DepthGroup(s.depth), 0.8f, &v);
  std::vector<float> out;
  NormaliseInto(std::move(v), 1.0f, &out);
  return out;
}

}  // namespace fedec::embed
