#include "common/embed/onnx_embedder.h"

#include <exception>

#include "common/base/files.h"
#include "fmt/format.h"
#include "opencv2/imgproc.hpp"

namespace fedec::embed {

StatusOr<std::unique_ptr<OnnxEmbedder>> OnnxEmbedder::Load(const std::string& path) {
  if (!base::PathExists(path)) {
    return NotFoundError(fmt::format("ONNX embedder '{}': file does not exist", path));
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const std::exception& e) {
    return InvalidArgumentError(
        fmt::format("ONNX embedder '{}': OpenCV cannot load it (export it with "
                    "tools/scripts/export_resnet18_onnx.py): {}",
                    path, e.what()));
  }
  if (net.empty()) return InvalidArgumentError(fmt::format("ONNX embedder '{}': empty net", path));
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  std::unique_ptr<OnnxEmbedder> embedder(new OnnxEmbedder(path, net));
  const int shape[4] = {1, 3, kInputSize, kInputSize};
  StatusOr<std::vector<float>> probe = embedder->Forward(cv::Mat(4, shape, CV_32F, cv::Scalar(0)));
  if (!probe.ok()) return probe.status();
  return embedder;
}

cv::Mat OnnxEmbedder::Preprocess(const cv::Mat& bgr) {
  cv::Mat resized, rgb;
  cv::resize(bgr, resized, cv::Size(kInputSize, kInputSize), 0, 0, cv::INTER_LINEAR);
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255.0);
  static const float kMean[3] = {0.485f, 0.456f, 0.406f}, kStd[3] = {0.229f, 0.224f, 0.225f};
  const int shape[4] = {1, 3, kInputSize, kInputSize};
  cv::Mat blob(4, shape, CV_32F);
  for (int c = 0; c < 3; ++c) {
    float* plane = blob.ptr<float>(0, c);
    for (int r = 0; r < kInputSize; ++r) {
      const cv::Vec3f* row = rgb.ptr<cv::Vec3f>(r);
      for (int x = 0; x < kInputSize; ++x) {
        plane[r * kInputSize + x] = (row[x][c] - kMean[c]) / kStd[c];
      }
    }
  }
  return blob;
}

StatusOr<std::vector<float>> OnnxEmbedder::Forward(const cv::Mat& blob) {
  cv::Mat out;
  try {
    net_.setInput(blob);
    out = net_.forward();
  } catch (const std::exception& e) {
    return InternalError(fmt::format("ONNX embedder '{}': forward failed: {}", path_, e.what()));
  }
  if (out.total() != static_cast<size_t>(kDim) || out.type() != CV_32F) {
    return InvalidArgumentError(fmt::format(
        "ONNX embedder '{}': output has {} values, want {} (a ResNet-18 without classifier)", path_,
        out.total(), kDim));
  }
  const float* p = out.ptr<float>();
  return std::vector<float>(p, p + kDim);
}

StatusOr<std::vector<float>> OnnxEmbedder::Embed(const data::Sample& sample) {
  if (sample.color.type() != CV_8UC3 || sample.color.empty()) {
    return InvalidArgumentError(fmt::format("{}: colour image must be 8-bit BGR, got type {}",
                                            name(), sample.color.type()));
  }
  return Forward(Preprocess(sample.color));
}

}  // namespace fedec::embed
