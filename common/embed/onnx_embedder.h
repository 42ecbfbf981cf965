// OnnxEmbedder: `onnx:PATH`, the paper's embedding network: a torchvision ResNet-18
// without its classifier, exported to ONNX by tools/scripts/export_resnet18_onnx.py
// (input 1x3x224x224, output 512 floats after global average pooling), run by OpenCV's
// dnn module on the CPU.
//
// Preprocessing as torchvision's ImageNet models expect: the BGR image is resized to
// 224x224 (bilinear), converted to RGB in [0, 1], and normalised per channel with mean
// (0.485, 0.456, 0.406) and std (0.229, 0.224, 0.225) before the blob is made (OpenCV
// 4.6's blobFromImage has a single scale factor, so it cannot do this itself).
//
// Thread-safety: not thread-safe (cv::dnn::Net keeps state); one per thread.
#ifndef FEDEC_COMMON_EMBED_ONNX_EMBEDDER_H_
#define FEDEC_COMMON_EMBED_ONNX_EMBEDDER_H_

#include <memory>
#include <string>

#include "common/embed/embedder.h"
#include "opencv2/dnn.hpp"

namespace fedec::embed {

class OnnxEmbedder final : public Embedder {
 public:
  static constexpr int kInputSize = 224;
  static constexpr int kDim = 512;

  // Loads and checks the network by running it once. Errors name the file: missing, not
  // loadable by OpenCV (e.g. it still has Identity nodes), or an output that is not 512-d.
  static StatusOr<std::unique_ptr<OnnxEmbedder>> Load(const std::string& path);

  std::string name() const override { return "onnx:" + path_; }
  int dim() const override { return kDim; }
  StatusOr<std::vector<float>> Embed(const data::Sample& sample) override;

  // The 1x3x224x224 float blob of a BGR image, normalised as above.
  static cv::Mat Preprocess(const cv::Mat& bgr);
  // Runs the network on a prepared blob. REQUIRES: blob is 1x3x224x224 CV_32F.
  StatusOr<std::vector<float>> Forward(const cv::Mat& blob);

 private:
  OnnxEmbedder(std::string path, cv::dnn::Net net) : path_(std::move(path)), net_(net) {}
  std::string path_;
  cv::dnn::Net net_;
};

}  // namespace fedec::embed

#endif  // FEDEC_COMMON_EMBED_ONNX_EMBEDDER_H_
