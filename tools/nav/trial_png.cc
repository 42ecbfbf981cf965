#include "tools/nav/trial_png.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tools/sim/terrain.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace fedec::nav {
namespace {

cv::Vec3b ToBgr(const cv::Vec3f& albedo, float gain) {
  return {static_cast<uint8_t>(std::clamp(albedo[0] * gain * 255.0f, 0.0f, 255.0f)),
          static_cast<uint8_t>(std::clamp(albedo[1] * gain * 255.0f, 0.0f, 255.0f)),
          static_cast<uint8_t>(std::clamp(albedo[2] * gain * 255.0f, 0.0f, 255.0f))};
}

}  // namespace

cv::Mat DrawTrial(const sim::World& world, const sim::Pose2D& start, const TrialResult& trial,
                  double reached_m) {
  const int n = world.cells();
  const float cell = world.cell_m(), half = world.half_size_m();
  cv::Mat image(n, n, CV_8UC3);
  auto pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>((x + half) / cell), static_cast<int>((half - y) / cell));
  };
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      image.at<cv::Vec3b>(n - 1 - iy, ix) = ToBgr(sim::Terrain(world.Cell(ix, iy)).bgr, 1.3f);
    }
  }
  for (const sim::Obstacle& o : world.obstacles()) {
    const float r = o.BoundRadius();
    const int x0 = std::max(0, static_cast<int>((o.x - r + half) / cell));
    const int x1 = std::min(n - 1, static_cast<int>((o.x + r + half) / cell));
    const int y0 = std::max(0, static_cast<int>((o.y - r + half) / cell));
    const int y1 = std::min(n - 1, static_cast<int>((o.y + r + half) / cell));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        if (o.CoversGround(world.CellCentre(ix), world.CellCentre(iy), 0.0f)) {
          image.at<cv::Vec3b>(n - 1 - iy, ix) = ToBgr(o.albedo, 0.6f);
        }
      }
    }
  }
  std::vector<cv::Point> path{pixel(start.x, start.y)};
  for (const sim::Pose2D& p : trial.path) path.push_back(pixel(p.x, p.y));
  cv::polylines(image, path, /*isClosed=*/false, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  cv::circle(image, path.front(), 4, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::circle(image, pixel(trial.goal_m.x(), trial.goal_m.y()), static_cast<int>(reached_m / cell),
             cv::Scalar(255, 80, 0), 2, cv::LINE_AA);
  if (trial.outcome == TrialOutcome::kCollision) {
    const cv::Point at = path.back();
    cv::line(image, at + cv::Point(-6, -6), at + cv::Point(6, 6), cv::Scalar(0, 0, 0), 2);
    cv::line(image, at + cv::Point(-6, 6), at + cv::Point(6, -6), cv::Scalar(0, 0, 0), 2);
  }
  return image;
}

Status WritePng(const std::string& path, const cv::Mat& image) {
  try {
    if (cv::imwrite(path, image)) return OkStatus();
  } catch (const cv::Exception& e) {
    return InternalError("writing PNG " + path + ": " + e.what());
  }
  return InternalError("writing PNG " + path + ": OpenCV could not write it");
}

}  // namespace fedec::nav
