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

}  // namespace

WayfastLabels PaintWayfastLabels(const World& world, const RobotSpec& robot, const Frame& frame,
                                 std::span<const RobotState> future,
                                 const WayfastLabelOptions& options) {
  const cv::Size size = frame.color.size();
  WayfastLabels out{cv::Mat::zeros(size, CV_8UC1), cv::Mat::zeros(size, CV_8UC1),
                    cv::Mat::zeros(size, CV_8UC1)};
  std::vector<Segment> moving;
  std::vector<Segment> stopped;  // The stopped robot and the space up to the obstacle.
  int hit_obstacle = -1;
  for (size_t i = 0; i + 1 < future.size(); ++i) {
    const Pose2D& a = future[i].pose;
    if (future[i + 1].collided) {
      const float reach = robot.radius_m + 0.35f;
      stopped.push_back(
          {{a.x, a.y}, {a.x + reach * std::cos(a.yaw), a.y + reach * std::sin(a.yaw)}});
      hit_obstacle = future[i + 1].obstacle;
      break;
    }
    const Pose2D& b = future[i + 1].pose;
    moving.push_back({{a.x, a.y}, {b.x, b.y}});
  }
  const float half_track = 0.5f * robot.track_width_m;
  // A box around every segment, grown by the widest reach, skips most pixels cheaply.
  cv::Point2f lo(1e30f, 1e30f), hi(-1e30f, -1e30f);
  for (const auto* list : {&moving, &stopped}) {
    for (const Segment& s : *list) {
      for (const cv::Point2f& e : {s.a, s.b}) {
        lo = cv::Point2f(std::min(lo.x, e.x), std::min(lo.y, e.y));
        hi = cv::Point2f(std::max(hi.x, e.x), std::max(hi.y, e.y));
      }
    }
  }
  const float grow = std::max(half_track + 0.1f, options.obstacle_reach_m);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const auto kind = static_cast<Hit::Kind>(frame.hit_kind.at<uint8_t>(r, c));
      if (kind == Hit::Kind::kSky) continue;
      const cv::Vec3f& q = frame.point.at<cv::Vec3f>(r, c);
      const cv::Point2f p(q[0], q[1]);
      if (p.x < lo.x - grow || p.x > hi.x + grow || p.y < lo.y - grow || p.y > hi.y + grow) {
        continue;
      }
      bool zero = false, on_path = false;
      if (kind == Hit::Kind::kObstacle) {
        if (q[2] > robot.height_m + 0.1f) continue;
        zero = (frame.obstacle.at<int32_t>(r, c) == hit_obstacle &&
                NearAny(p, stopped, half_track + 0.1f)) ||
               NearAny(p, moving, options.obstacle_reach_m) ||
               NearAny(p, stopped, options.obstacle_reach_m);
      } else {
        zero = NearAny(p, stopped, half_track);
        on_path = !zero && NearAny(p, moving, half_track);
      }
      if (zero) {
        out.path.at<uint8_t>(r, c) = 255;
      } else if (on_path) {
        const TerrainSpec& t = Terrain(world.TerrainAt(p.x, p.y));
        out.path.at<uint8_t>(r, c) = 255;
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
