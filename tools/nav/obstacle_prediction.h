// ObstaclePrediction: what a model predicts on the pixels of one obstacle, over a set of
// frames. The adaptation scenario (adaptation.h) reads it on the low branch's pixels over
// run 1's frames, before and after each update: a direct measure of what an update learnt
// about the branch, less noisy than whether the next run happens to avoid it.
//
// A pixel counts when the renderer says it shows the obstacle (Frame::obstacle == index),
// its depth is a return within (0, max_depth_m] (what the ground projection places on the
// planner's map), its prediction is finite, and, given a mask, the mask is non-zero there
// (e.g. the labels' path mask: the pixels a training loss reaches). Over those pixels: the
// mean mu_hat (the obstacle's true mu is 0, so this is also the model's error there) and
// the share below `obstacle_mu` (0.15, where the MPC's obstacle term starts: the share the
// planner sees as an obstacle at all). Frames without a counted pixel count in frames()
// but not in frames_with_pixels(); with no pixel at all the mean and share are NaN.
//
// Thread-safety: not thread-safe; a plain accumulator.
#ifndef FEDEC_TOOLS_NAV_OBSTACLE_PREDICTION_H_
#define FEDEC_TOOLS_NAV_OBSTACLE_PREDICTION_H_

#include <cstdint>
#include <span>

#include "tools/sim/renderer.h"

namespace fedec::nav {

class ObstaclePrediction {
 public:
  ObstaclePrediction(int obstacle, double max_depth_m, double obstacle_mu = 0.15)
      : obstacle_(obstacle), max_depth_m_(max_depth_m), obstacle_mu_(obstacle_mu) {}

  // REQUIRES: `predicted` is frame-sized (row-major); `mask` is empty or a CV_8UC1 image of
  // the frame's size.
  void Add(const sim::Frame& frame, std::span<const float> predicted,
           const cv::Mat& mask = cv::Mat());

  int obstacle() const { return obstacle_; }
  int frames() const { return frames_; }
  int frames_with_pixels() const { return frames_with_pixels_; }
  int64_t pixels() const { return pixels_; }
  double mean_mu_hat() const;              // NaN without pixels.
  double share_below_obstacle_mu() const;  // NaN without pixels.

 private:
  int obstacle_;
  double max_depth_m_, obstacle_mu_;
  int frames_ = 0, frames_with_pixels_ = 0;
  int64_t pixels_ = 0, below_ = 0;
  double sum_ = 0;
};

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_OBSTACLE_PREDICTION_H_
