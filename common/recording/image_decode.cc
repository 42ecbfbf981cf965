#include "common/recording/image_decode.h"

#include <cmath>
#include <cstring>
#include <exception>

#include "fmt/format.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace fedec::recording {
namespace {

// The raw image's pixels as a Mat of `type` (copied: the message owns its bytes), after
// checking that its step and data cover height x width pixels.
StatusOr<cv::Mat> RawPixels(const RawImage& image, int type) {
  const size_t row_bytes = static_cast<size_t>(image.width) * CV_ELEM_SIZE(type);
  if (image.width == 0 || image.height == 0 || image.step < row_bytes ||
      image.data.size() < static_cast<size_t>(image.step) * image.height) {
    return InvalidArgumentError(
        fmt::format("{} image {}x{} with step {} and {} data bytes: need step >= {} and {} bytes",
                    image.encoding, image.width, image.height, image.step, image.data.size(),
                    row_bytes, static_cast<size_t>(image.step) * image.height));
  }
  if (image.is_bigendian && CV_ELEM_SIZE1(type) > 1) {
    return UnimplementedError(fmt::format("{} image is big-endian", image.encoding));
  }
  cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), type,
               const_cast<uint8_t*>(image.data.data()), image.step);
  return view.clone();
}

StatusOr<cv::Mat> Imdecode(const std::vector<uint8_t>& bytes, int flags, const std::string& what) {
  cv::Mat out;
  try {
    out = cv::imdecode(bytes, flags);
  } catch (const std::exception& e) {
    return DataLossError(fmt::format("decoding {} ({} bytes): {}", what, bytes.size(), e.what()));
  }
  if (out.empty()) {
    return DataLossError(fmt::format("decoding {} ({} bytes) failed", what, bytes.size()));
  }
  return out;
}

}  // namespace

cv::Mat MetresToMillimetres(const cv::Mat& metres) {
  cv::Mat out(metres.size(), CV_16UC1);
  for (int r = 0; r < metres.rows; ++r) {
    const float* in = metres.ptr<float>(r);
    uint16_t* o = out.ptr<uint16_t>(r);
    for (int c = 0; c < metres.cols; ++c) {
      const float m = in[c];
      if (!std::isfinite(m) || m <= 0) {
        o[c] = 0;
      } else {
        o[c] = static_cast<uint16_t>(std::min(65535.0f, std::round(m * 1000.0f)));
      }
    }
  }
  return out;
}

StatusOr<cv::Mat> DecodeColor(const RawImage& image) {
  const std::string& e = image.encoding;
  cv::Mat out;
  if (e == "bgr8" || e == "8UC3") {
    return RawPixels(image, CV_8UC3);
  } else if (e == "rgb8") {
    ASSIGN_OR_RETURN(cv::Mat rgb, RawPixels(image, CV_8UC3));
    cv::cvtColor(rgb, out, cv::COLOR_RGB2BGR);
  } else if (e == "bgra8" || e == "rgba8") {
    ASSIGN_OR_RETURN(cv::Mat four, RawPixels(image, CV_8UC4));
    cv::cvtColor(four, out, e == "bgra8" ? cv::COLOR_BGRA2BGR : cv::COLOR_RGBA2BGR);
  } else if (e == "mono8" || e == "8UC1") {
    ASSIGN_OR_RETURN(cv::Mat grey, RawPixels(image, CV_8UC1));
    cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  } else {
    return InvalidArgumentError(
        fmt::format("colour image encoding '{}' is not one of bgr8, rgb8, bgra8, rgba8, mono8", e));
  }
  return out;
}

StatusOr<cv::Mat> DecodeColor(const CompressedImage& image) {
  ASSIGN_OR_RETURN(cv::Mat out, Imdecode(image.data, cv::IMREAD_COLOR,
                                         fmt::format("'{}' colour image", image.format)));
  return out;
}

StatusOr<cv::Mat> DecodeDepth(const RawImage& image) {
  const std::string& e = image.encoding;
  if (e == "16UC1" || e == "mono16") return RawPixels(image, CV_16UC1);
  if (e == "32FC1") {
    ASSIGN_OR_RETURN(cv::Mat metres, RawPixels(image, CV_32FC1));
    return MetresToMillimetres(metres);
  }
  return InvalidArgumentError(
      fmt::format("depth image encoding '{}' is not one of 16UC1, mono16, 32FC1", e));
}

StatusOr<cv::Mat> DecodeDepth(const CompressedImage& image) {
  const std::string& f = image.format;
  const bool depth_png = f.find("compressedDepth") != std::string::npos;
  const bool metres = f.rfind("32FC1", 0) == 0;
  if (!depth_png) {
    return InvalidArgumentError(
        fmt::format("compressed depth format '{}' is not '16UC1; compressedDepth' or '32FC1; "
                    "compressedDepth'",
                    f));
  }
  // compressed_depth_image_transport: int32 format, float depthQuantA, float depthQuantB.
  constexpr size_t kHeaderBytes = 12;
  if (image.data.size() <= kHeaderBytes) {
    return DataLossError(
        fmt::format("compressed depth '{}' has only {} bytes", f, image.data.size()));
  }
  float quant[2];
  std::memcpy(quant, image.data.data() + 4, sizeof(quant));
  const std::vector<uint8_t> png(image.data.begin() + kHeaderBytes, image.data.end());
  ASSIGN_OR_RETURN(cv::Mat raw,
                   Imdecode(png, cv::IMREAD_UNCHANGED, fmt::format("'{}' depth image", f)));
  if (raw.type() != CV_16UC1) {
    return DataLossError(
        fmt::format("compressed depth '{}' decodes to type {}, want 16-bit", f, raw.type()));
  }
  if (!metres) return raw;
  // Inverse-depth quantisation: depth = quantA / (value - quantB), 0 = no return.
  cv::Mat m(raw.size(), CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) {
      const uint16_t v = raw.at<uint16_t>(r, c);
      m.at<float>(r, c) = v == 0 ? 0.0f : quant[0] / (static_cast<float>(v) - quant[1]);
    }
  }
  return MetresToMillimetres(m);
}

RawImage ToRawImage(const cv::Mat& image, const char* encoding, int64_t stamp_ns,
                    const char* frame_id) {
  RawImage im;
  im.stamp_ns = stamp_ns;
  im.frame_id = frame_id;
  im.height = static_cast<uint32_t>(image.rows);
  im.width = static_cast<uint32_t>(image.cols);
  im.encoding = encoding;
  im.step = static_cast<uint32_t>(image.cols * image.elemSize());
  const cv::Mat packed = image.isContinuous() ? image : image.clone();
  im.data.assign(packed.data, packed.data + packed.total() * packed.elemSize());
  return im;
}

}  // namespace fedec::recording
