#include "common/recording/traction_track.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::recording {

TractionTrack TractionTrack::Build(std::vector<TrajectorySegment> segments, const MheOptions& mhe,
                                   bool center_window) {
  TractionTrack track;
  track.lead_s_ = center_window ? 0.5 * mhe.window_s : 0.0;
  for (TrajectorySegment& s : segments) {
    std::vector<TractionEstimate> estimates = EstimateTraction(s, mhe);
    track.segments_.push_back({std::move(s), std::move(estimates)});
  }
  return track;
}

const TrajectorySegment* TractionTrack::SegmentAt(double t_s) const {
  for (const Entry& e : segments_) {
    if (t_s >= e.segment.t0_s - 1e-9 && t_s <= e.segment.t_end_s() + 1e-9) return &e.segment;
  }
  return nullptr;
}

const TractionEstimate& TractionTrack::EstimateAt(const TrajectorySegment& segment,
                                                  double t_s) const {
  for (const Entry& e : segments_) {
    if (&e.segment != &segment) continue;
    const double u = std::round((t_s + lead_s_ - segment.t0_s) / segment.dt_s);
    const size_t k =
        static_cast<size_t>(std::clamp(u, 0.0, static_cast<double>(e.estimates.size() - 1)));
    return e.estimates[k];
  }
  CHECK(false) << "segment not of this track";
  return segments_.front().estimates.front();
}

namespace {

bool CollidedAt(const TrajectorySegment& segment, double t_s) {
  if (segment.collided.empty()) return false;
  const auto k = static_cast<int64_t>(std::llround((t_s - segment.t0_s) / segment.dt_s));
  const int64_t last = static_cast<int64_t>(segment.collided.size()) - 1;
  return segment.collided[static_cast<size_t>(std::clamp<int64_t>(k, 0, last))] != 0;
}

// The stopped robot's reach: `stop` and points every 5 cm up to reach_m ahead of it along
// `yaw_rad` (both in the path's frame), untraversable.
void AppendStop(const PathPoint& stop, double yaw_rad, double reach_m,
                std::vector<PathPoint>* out) {
  constexpr double kStepM = 0.05;
  const int steps = static_cast<int>(std::ceil(reach_m / kStepM));
  for (int i = 0; i <= steps; ++i) {
    const double d = std::min(reach_m, i * kStepM);
    out->push_back(
        {stop.x_m + d * std::cos(yaw_rad), stop.y_m + d * std::sin(yaw_rad), 0.0, 0.0});
  }
}

}  // namespace

std::vector<PathPoint> TractionTrack::FuturePath(const TrajectorySegment& segment, double t_s,
                                                 double horizon_s, double stop_reach_m) const {
  const TimedPose here = segment.PoseAt(t_s);
  const double c = std::cos(here.yaw_rad), s = std::sin(here.yaw_rad);
  const double end = std::min(t_s + horizon_s, segment.t_end_s());
  std::vector<PathPoint> out;
  for (double t = t_s;; t += segment.dt_s) {
    const double at = std::min(t, end);
    const TimedPose p = segment.PoseAt(at);
    const double dx = p.x_m - here.x_m, dy = p.y_m - here.y_m;
    const PathPoint point{c * dx + s * dy, -s * dx + c * dy, 0, 0};
    if (stop_reach_m > 0 && CollidedAt(segment, at)) {
      AppendStop(point, p.yaw_rad - here.yaw_rad, stop_reach_m, &out);
      break;
    }
    const TractionEstimate& e = EstimateAt(segment, at);
    out.push_back({point.x_m, point.y_m, e.mu, e.nu});
    if (at >= end) break;
  }
  return out;
}

std::vector<TractionTrack::Sample> TractionTrack::Samples() const {
  std::vector<Sample> out;
  for (const Entry& e : segments_) {
    for (size_t k = 0; k < e.segment.size(); ++k) {
      out.push_back({e.segment.poses[k], EstimateAt(e.segment, e.segment.poses[k].t_s)});
    }
  }
  return out;
}

}  // namespace fedec::recording
