// TractionTrack: segment lookup by time, the future path in base_link, and the centred
// window's lead when estimates are looked up.
#include "common/recording/traction_track.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::recording {
namespace {

// 4 s at 10 Hz heading north (yaw pi/2) from (3, 4), commanded 1 m/s: the first half at
// 1 m/s, the second at 0.5 m/s (the wheels slip).
TrajectorySegment NorthboundSegment() {
  TrajectorySegment s;
  s.t0_s = 10.0;
  s.dt_s = 0.1;
  double y = 4.0;
  for (int k = 0; k <= 40; ++k) {
    s.poses.push_back({s.t0_s + 0.1 * k, 3.0, y, std::numbers::pi / 2});
    s.commands.push_back({s.t0_s + 0.1 * k, 1.0, 0.0});
    s.collided.push_back(0);
    y += k < 20 ? 0.1 : 0.05;
  }
  return s;
}

TEST(TractionTrack, FindsTheSegmentHoldingATime) {
  const TractionTrack track = TractionTrack::Build({NorthboundSegment()}, MheOptions{}, true);
  ASSERT_EQ(track.segments(), 1u);
  EXPECT_EQ(track.SegmentAt(9.9), nullptr);
  EXPECT_NE(track.SegmentAt(10.0), nullptr);
  EXPECT_NE(track.SegmentAt(14.0), nullptr);
  EXPECT_EQ(track.SegmentAt(14.1), nullptr);
}

TEST(TractionTrack, FuturePathIsInBaseLinkAndEndsAtTheHorizonOrTheSegment) {
  const TractionTrack track = TractionTrack::Build({NorthboundSegment()}, MheOptions{}, true);
  const TrajectorySegment& s = *track.SegmentAt(10.5);
  // Poses are sums of 0.1 steps and the rotation goes through cos(pi/2) != 0 exactly:
  // positions to 1e-9.
  const std::vector<PathPoint> path = track.FuturePath(s, 10.5, 1.0);
  // One point a grid step, the last at the horizon: 11, or 12 when the summed steps fall
  // a rounding short of the horizon and the horizon itself comes as one more point.
  ASSERT_GE(path.size(), 11u);
  ASSERT_LE(path.size(), 12u);
  EXPECT_NEAR(path.front().x_m, 0.0, 1e-9);
  EXPECT_NEAR(path.front().y_m, 0.0, 1e-9);
  for (size_t k = 0; k < path.size(); ++k) {
    // North is straight ahead: base_link +x, at 1 m/s in the first half.
    EXPECT_NEAR(path[k].x_m, std::min(0.1 * static_cast<double>(k), 1.0), 1e-9) << k;
    EXPECT_NEAR(path[k].y_m, 0.0, 1e-9) << k;
  }
  // From 0.25 s before the end, a 1 s horizon stops at the end: 0.25 s at 0.5 m/s.
  const std::vector<PathPoint> tail = track.FuturePath(s, 13.75, 1.0);
  EXPECT_NEAR(tail.back().x_m, 0.125, 1e-9);
  EXPECT_LE(tail.size(), 4u);
}

TEST(TractionTrack, FuturePathStopsWhereTheCollisionSignalFiresAndMarksTheReachUntraversable) {
  TrajectorySegment bumped = NorthboundSegment();
  for (size_t k = 15; k < bumped.collided.size(); ++k) bumped.collided[k] = 1;  // From 11.5 s.
  const TractionTrack track = TractionTrack::Build({bumped}, MheOptions{}, true);
  const TrajectorySegment& s = *track.SegmentAt(10.5);
  const std::vector<PathPoint> path = track.FuturePath(s, 10.5, 3.0, /*stop_reach_m=*/0.6);
  // Driven: 10.5 s to 11.4 s, ten points at 1 m/s, with the estimated traction.
  ASSERT_GT(path.size(), 10u);
  for (size_t k = 0; k < 10; ++k) {
    EXPECT_NEAR(path[k].x_m, 0.1 * static_cast<double>(k), 1e-9) << k;
    EXPECT_GT(path[k].mu, 0.0) << k;
  }
  // Then the pose where it fired (1.0 m ahead) and 0.6 m beyond it along the heading, in
  // 5 cm steps, all untraversable (exactly 0: assigned, not estimated).
  ASSERT_EQ(path.size(), 10u + 13u);
  for (size_t k = 10; k < path.size(); ++k) {
    EXPECT_NEAR(path[k].x_m, 1.0 + 0.05 * static_cast<double>(k - 10), 1e-9) << k;
    EXPECT_NEAR(path[k].y_m, 0.0, 1e-9) << k;
    EXPECT_EQ(path[k].mu, 0.0) << k;
    EXPECT_EQ(path[k].nu, 0.0) << k;
  }
  // Without a reach the signal is ignored: the path runs to the horizon as before.
  EXPECT_GT(track.FuturePath(s, 10.5, 3.0).back().x_m, 2.0);
}

TEST(TractionTrack, ACentredWindowLooksHalfAWindowAheadClampedToTheSegment) {
  MheOptions mhe;
  mhe.window_s = 2.0;
  const TractionTrack centred = TractionTrack::Build({NorthboundSegment()}, mhe, true);
  const TractionTrack trailing = TractionTrack::Build({NorthboundSegment()}, mhe, false);
  const TrajectorySegment& c = *centred.SegmentAt(11.0);
  const TrajectorySegment& t = *trailing.SegmentAt(11.0);
  // The estimates change along the slip (else the equalities below would hold without
  // any lead).
  ASSERT_NE(trailing.EstimateAt(t, 12.5).mu, trailing.EstimateAt(t, 13.5).mu);
  // Both tracks ran the same estimator on the same segment: the same doubles, so the
  // lookups are compared exactly.
  for (const double at : {10.0, 11.0, 12.5}) {
    EXPECT_EQ(centred.EstimateAt(c, at).mu, trailing.EstimateAt(t, at + 1.0).mu) << at;
    EXPECT_EQ(centred.EstimateAt(c, at).nu, trailing.EstimateAt(t, at + 1.0).nu) << at;
  }
  // Past the end minus half a window, the centred lookup stays on the last estimate.
  EXPECT_EQ(centred.EstimateAt(c, 13.8).mu, trailing.EstimateAt(t, 14.0).mu);
}

TEST(TractionTrack, SamplesListEveryGridPointInTimeOrder) {
  const TractionTrack track = TractionTrack::Build({NorthboundSegment()}, MheOptions{}, true);
  const std::vector<TractionTrack::Sample> samples = track.Samples();
  ASSERT_EQ(samples.size(), 41u);
  for (size_t k = 1; k < samples.size(); ++k) {
    EXPECT_GT(samples[k].pose.t_s, samples[k - 1].pose.t_s);
  }
}

}  // namespace
}  // namespace fedec::recording
