#include "tools/sim/labels.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::sim {
namespace {

struct Segment {
  cv::Point2f a, b;
};

float DistanceToSegment(const cv::Point2f& p, const Segment& s) {
  const cv::Point2f ab = s.b - s.a, ap = p - s.a;
  const float len2 = ab.dot(ab);
  const float u = len2 > 1e-12f ? std::clamp(ap.dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  const cv::Point2f q = s.a + u * ab;
  return std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y));
}

bool NearAny(const cv::Point2f& p, const std::vector<Segment>& segments, float reach) {
  for (const Segment& s : segments) {
    if (DistanceToSegment(p, s) <= reach) return true;
  }
  return false;
}

// The robot's future path as segments on the ground: where it moves, and where it stops
// against an obstacle (the stopped robot and the space up to that obstacle), with a box
// around all of them.
struct FuturePath {
  std::vector<Segment> moving, stopped;
  int hit_obstacle = -1;
  cv::Point2f lo{1e30f, 1e30f}, hi{-1e30f, -1e30f};
};

FuturePath TraceFuture(const RobotSpec& robot, std::span<const RobotState> future) {
  FuturePath path;
  for (size_t i = 0; i + 1 < future.size(); ++i) {
    const Pose2D& a = future[i].pose;
    if (future[i + 1].collided) {
      const float reach = robot.radius_m + 0.35f;
      path.stopped.push_back(
          {{a.x, a.y}, {a.x + reach * std::cos(a.yaw), a.y + reach * std::sin(a.yaw)}});
      path.hit_obstacle = future[i + 1].obstacle;
      break;
    }
    const Pose2D& b = future[i + 1].pose;
    path.moving.push_back({{a.x, a.y}, {b.x, b.y}});
  }
  for (const auto* list : {&path.moving, &path.stopped}) {
    for (const Segment& s : *list) {
      for (const cv::Point2f& e : {s.a, s.b}) {
        path.lo = cv::Point2f(std::min(path.lo.x, e.x), std::min(path.lo.y, e.y));
        path.hi = cv::Point2f(std::max(path.hi.x, e.x), std::max(path.hi.y, e.y));
      }
    }
  }
  return path;
}

enum class PixelLabel { kNone, kZero, kOnPath };

// A pixel's label: kZero for what stops the robot (the obstacle it hits, obstacles within
// reach of its path, the ground under it once stopped), kOnPath for ground it drives over.
PixelLabel LabelPixel(const RobotSpec& robot, const Frame& frame, const FuturePath& path,
                      const WayfastLabelOptions& options, int r, int c) {
  const float half_track = 0.5f * robot.track_width_m;
  const auto kind = static_cast<Hit::Kind>(frame.hit_kind.at<uint8_t>(r, c));
  const cv::Vec3f& q = frame.point.at<cv::Vec3f>(r, c);
  const cv::Point2f p(q[0], q[1]);
  if (kind == Hit::Kind::kObstacle) {
    if (q[2] > robot.height_m + 0.1f) return PixelLabel::kNone;
    const bool zero = (frame.obstacle.at<int32_t>(r, c) == path.hit_obstacle &&
                       NearAny(p, path.stopped, half_track + 0.1f)) ||
                      NearAny(p, path.moving, options.obstacle_reach_m) ||
                      NearAny(p, path.stopped, options.obstacle_reach_m);
    return zero ? PixelLabel::kZero : PixelLabel::kNone;
  }
  if (NearAny(p, path.stopped, half_track)) return PixelLabel::kZero;
  return NearAny(p, path.moving, half_track) ? PixelLabel::kOnPath : PixelLabel::kNone;
}

}  // namespace

WayfastLabels PaintWayfastLabels(const World& world, const RobotSpec& robot, const Frame& frame,
                                 std::span<const RobotState> future,
                                 const WayfastLabelOptions& options) {
  const cv::Size size = frame.color.size();
  WayfastLabels out{cv::Mat::zeros(size, CV_8UC1), cv::Mat::zeros(size, CV_8UC1),
                    cv::Mat::zeros(size, CV_8UC1)};
  const FuturePath path = TraceFuture(robot, future);
  // The box around the path, grown by the widest reach, skips most pixels cheaply.
  const float grow = std::max(0.5f * robot.track_width_m + 0.1f, options.obstacle_reach_m);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      if (static_cast<Hit::Kind>(frame.hit_kind.at<uint8_t>(r, c)) == Hit::Kind::kSky) continue;
      const cv::Vec3f& q = frame.point.at<cv::Vec3f>(r, c);
      if (q[0] < path.lo.x - grow || q[0] > path.hi.x + grow || q[1] < path.lo.y - grow ||
          q[1] > path.hi.y + grow) {
        continue;
      }
      const PixelLabel label = LabelPixel(robot, frame, path, options, r, c);
      if (label == PixelLabel::kNone) continue;
      out.path.at<uint8_t>(r, c) = 255;
      if (label == PixelLabel::kOnPath) {
        const TerrainSpec& t = Terrain(world.TerrainAt(q[0], q[1]));
        out.mu.at<uint8_t>(r, c) = TractionByte(t.mu);
        out.nu.at<uint8_t>(r, c) = TractionByte(t.nu);
      }
    }
  }
  return out;
}

BadgrLabels MakeBadgrLabels(const Episode& episode, int step, int horizon) {
  CHECK(step >= 0 && step < episode.steps());
  CHECK_GE(horizon, 1);
  BadgrLabels out;
  for (int t = 0; t < horizon; ++t) {
    const int k = step + t;
    const bool past_end = k >= episode.steps();
    out.actions.push_back(episode.commands[std::min(k, episode.steps() - 1)]);
    const bool collided = episode.collision_step >= 0 && k >= episode.collision_step;
    out.collision.push_back(collided ? 1 : 0);
    out.done.push_back(past_end && !collided ? 1 : 0);
  }
  return out;
}

}  // namespace fedec::sim
