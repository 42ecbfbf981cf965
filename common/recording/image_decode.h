// Image decoding: the pixels of sensor_msgs/Image and sensor_msgs/CompressedImage messages
// as the WayFAST dataset stores them (dataset FORMAT.md): colour as 8-bit BGR, depth as
// 16-bit millimetres with 0 for "no return".
//
// Colour encodings: bgr8, rgb8, bgra8, rgba8, mono8 (raw) and any format OpenCV decodes
// (jpeg, png). Depth encodings: 16UC1 / mono16 (millimetres, as RealSense and ZED publish
// them), 32FC1 (metres; NaN, infinity and non-positive values read as no return, values
// past 65.535 m are clamped), and compressed "16UC1; compressedDepth" / "32FC1;
// compressedDepth" from compressed_depth_image_transport (a 12-byte header, then a PNG).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_RECORDING_IMAGE_DECODE_H_
#define FEDEC_COMMON_RECORDING_IMAGE_DECODE_H_

#include "common/base/statusor.h"
#include "common/recording/ros1_bag.h"
#include "opencv2/core.hpp"

namespace fedec::recording {

// CV_8UC3 BGR. Errors (INVALID_ARGUMENT / DATA_LOSS) name the encoding and the sizes.
StatusOr<cv::Mat> DecodeColor(const RawImage& image);
StatusOr<cv::Mat> DecodeColor(const CompressedImage& image);

// CV_16UC1 millimetres.
StatusOr<cv::Mat> DecodeDepth(const RawImage& image);
StatusOr<cv::Mat> DecodeDepth(const CompressedImage& image);

// Metres (CV_32FC1) to millimetres (CV_16UC1) with the rules above.
cv::Mat MetresToMillimetres(const cv::Mat& metres);

// The inverse of DecodeColor/DecodeDepth for writers: `image`'s rows, packed without
// padding, as a sensor_msgs/Image with `encoding` (e.g. "bgr8", "16UC1").
RawImage ToRawImage(const cv::Mat& image, const char* encoding, int64_t stamp_ns,
                    const char* frame_id);

}  // namespace fedec::recording

#endif  // FEDEC_COMMON_RECORDING_IMAGE_DECODE_H_
