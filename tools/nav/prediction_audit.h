// PredictionAudit: how a model's per-pixel traversability compares with the oracle's on the
// frames a trial actually saw, so that a navigation failure can be put down to the model
// or to the planner. Over the pixels the ground projection uses (depth in
// (0, max_depth_m]): on ground pixels the mean |mu_hat - mu| and the mean signed error
// (positive = the model thinks the ground is better than it is); on obstacle pixels no
// higher than max_point_height_m (what the robot's body can touch) the mean mu_hat (an
// obstacle's mu is 0, so this is the model's error there) and the share of them predicted
// below `obstacle_mu` (0.15 by default, where the planner's obstacle term starts: the
// share of obstacle pixels the planner sees as obstacles at all).
//
// Thread-safety: not thread-safe; one per trial loop.
#ifndef FEDEC_TOOLS_NAV_PREDICTION_AUDIT_H_
#define FEDEC_TOOLS_NAV_PREDICTION_AUDIT_H_

#include <cstdint>
#include <span>

#include "tools/sim/renderer.h"

namespace fedec::nav {

class PredictionAudit {
 public:
  PredictionAudit(double max_depth_m, double max_point_height_m, double obstacle_mu = 0.15)
      : max_depth_m_(max_depth_m),
        max_point_height_m_(max_point_height_m),
        obstacle_mu_(obstacle_mu) {}

  // REQUIRES: both spans are frame-sized (row-major); `oracle` from OracleTraversability.
  void Add(const sim::Frame& frame, std::span<const float> predicted,
           std::span<const float> oracle);

  int64_t ground_pixels() const { return ground_; }
  int64_t obstacle_pixels() const { return obstacle_; }
  double ground_mean_abs_error() const { return ground_ ? ground_abs_ / ground_ : 0; }
  double ground_mean_signed_error() const { return ground_ ? ground_signed_ / ground_ : 0; }
  double obstacle_mean_prediction() const { return obstacle_ ? obstacle_sum_ / obstacle_ : 0; }
  double obstacle_share_below_obstacle_mu() const {
    return obstacle_ ? static_cast<double>(obstacle_below_) / obstacle_ : 0;
  }

 private:
  double max_depth_m_, max_point_height_m_, obstacle_mu_;
  int64_t ground_ = 0, obstacle_ = 0, obstacle_below_ = 0;
  double ground_abs_ = 0, ground_signed_ = 0, obstacle_sum_ = 0;
};

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_PREDICTION_AUDIT_H_
