// TractionTrack: a recording's trajectory segments with the traction the moving-horizon
// estimator found along them, looked up by time: the robot's pose at an image's time, and
// its future path from there (in base_link at that time) with mu, nu at every point.
//
// Offline, the estimate for time t comes from the window centred on t when
// `center_window` is set (the window ending at t + window_s / 2, clamped to the segment):
// an online estimator's window trails the robot by half its length, which would paint a
// terrain's traction a metre past where it begins.
//
// Thread-safety: immutable after Build.
#ifndef FEDEC_COMMON_RECORDING_TRACTION_TRACK_H_
#define FEDEC_COMMON_RECORDING_TRACTION_TRACK_H_

#include <vector>

#include "common/recording/path_labels.h"
#include "common/recording/traction_mhe.h"
#include "common/recording/trajectory.h"

namespace fedec::recording {

class TractionTrack {
 public:
  static TractionTrack Build(std::vector<TrajectorySegment> segments, const MheOptions& mhe,
                             bool center_window);

  // The segment whose span holds t_s, or nullptr.
  const TrajectorySegment* SegmentAt(double t_s) const;
  // The estimate in force at t_s on `segment`. REQUIRES: segment from SegmentAt.
  const TractionEstimate& EstimateAt(const TrajectorySegment& segment, double t_s) const;
  // The future centre path from t_s to min(t_s + horizon_s, the segment's end), one point
  // per grid sample, in base_link at t_s (the first point is the origin).
  //
  // With stop_reach_m > 0 the path also ends at the first grid sample the collision
  // signal covers (segment.collided): the robot stopped there against something, so that
  // pose and the stop_reach_m ahead of it (points every 5 cm along its heading) carry
  // mu = nu = 0, what WayFAST's estimator reads of a robot pushing against an obstacle
  // and what the synthetic world's labels paint (tools/sim/labels.h).
  std::vector<PathPoint> FuturePath(const TrajectorySegment& segment, double t_s,
                                    double horizon_s, double stop_reach_m = 0) const;

  size_t segments() const { return segments_.size(); }
  // Every grid sample's time, pose and estimate, in time order (for reports and studies).
  struct Sample {
    TimedPose pose;
    TractionEstimate estimate;
  };
  std::vector<Sample> Samples() const;

 private:
  struct Entry {
    TrajectorySegment segment;
    std::vector<TractionEstimate> estimates;
  };
  std::vector<Entry> segments_;
  double lead_s_ = 0;
};

}  // namespace fedec::recording

#endif  // FEDEC_COMMON_RECORDING_TRACTION_TRACK_H_
