// Sample: one training example as datasets hand it to trainers and embedders, and
// SampleSource: an indexed collection of them (a dataset folder, a split of one, or a
// synthetic generator).
//
// A Sample holds the images of the WayFAST format exactly as they are on disk (8-bit BGR
// colour, 16-bit millimetre depth, 8-bit path mask and traction labels); normalisation
// and augmentation are the trainer's business, so that every consumer sees the same
// bytes. BADGR samples add an action sequence and per-step collision labels.
//
// Thread-safety: Sample is a value (cv::Mat copies share pixels; clone() to modify).
// SampleSource implementations document their own; Get() must be safe to call from
// several threads at once.
#ifndef FEDEC_COMMON_DATA_SAMPLE_H_
#define FEDEC_COMMON_DATA_SAMPLE_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/base/statusor.h"
#include "opencv2/core.hpp"

namespace fedec::data {

struct Sample {
  cv::Mat color;  // CV_8UC3, BGR, H x W.
  cv::Mat depth;  // CV_16UC1, millimetres; 0 = no depth return.
  cv::Mat path;   // CV_8UC1; 255 on the robot's future footprint, 0 elsewhere.
  cv::Mat mu;     // CV_8UC1; traction mu * 255 on the path, 0 elsewhere.
  cv::Mat nu;     // CV_8UC1; traction nu * 255 on the path, 0 elsewhere.

  // BADGR extension (empty for WayFAST-only samples), one entry per planning step:
  // the commanded (v in m/s, omega in rad/s), collision[t] = 1 once the robot has
  // collided at or before step t, and done[t] = 1 once the episode has ended at or
  // before step t (those steps carry no label and are masked out of the loss).
  std::vector<std::array<float, 2>> actions;
  std::vector<uint8_t> collision;
  std::vector<uint8_t> done;

  bool has_actions() const { return !actions.empty(); }
};

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual size_t size() const = 0;
  // REQUIRES: index < size(). Errors (a file gone, a corrupt image) name the file.
  virtual StatusOr<Sample> Get(size_t index) const = 0;
};

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_SAMPLE_H_
