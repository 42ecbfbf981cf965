#include "tools/sim/preview.h"

#include <cmath>
#include <exception>

#include "tools/sim/robot_data.h"
#include "fmt/format.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace fedec::sim {
namespace {

constexpr int kScale = 2;
constexpr int kTitle = 18;

cv::Mat DepthTile(const cv::Mat& depth_mm) {
  // Log scale from 0.3 m (255, warm) to 20 m (0, cold).
  cv::Mat metres, scaled;
  depth_mm.convertTo(metres, CV_32F, 1.0 / 1000.0);
  cv::max(metres, 0.3, metres);
  cv::log(metres, metres);
  const double lo = std::log(0.3), hi = std::log(20.0);
  metres.convertTo(scaled, CV_8UC1, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));
  cv::Mat tile;
  cv::applyColorMap(scaled, tile, cv::COLORMAP_TURBO);
  tile.setTo(cv::Scalar::all(0), depth_mm == 0);
  return tile;
}

cv::Mat LabelTile(const data::Sample& s) {
  cv::Mat tile = s.color * 0.45;
  for (int r = 0; r < tile.rows; ++r) {
    for (int c = 0; c < tile.cols; ++c) {
      if (s.path.at<uint8_t>(r, c) == 0) continue;
      const int mu = s.mu.at<uint8_t>(r, c);
      tile.at<cv::Vec3b>(r, c) =
          cv::Vec3b(0, static_cast<uint8_t>(mu), static_cast<uint8_t>(255 - mu));
    }
  }
  return tile;
}

}  // namespace

cv::Mat MakeContactSheet(const FleetSpec& spec, int frames) {
  const int tile_w = spec.width * kScale, tile_h = spec.height * kScale;
  const auto envs = AllEnvironments();
  cv::Mat sheet(static_cast<int>(envs.size()) * (tile_h + kTitle), frames * 3 * tile_w, CV_8UC3,
                cv::Scalar::all(255));
  for (size_t e = 0; e < envs.size(); ++e) {
    RobotDataOptions options;
    options.environment = envs[e];
    options.seed = spec.seed * 1000 + e;
    options.camera.height = spec.height;
    options.camera.width = spec.width;
    RobotDataGenerator generator(options);
    const int y0 = static_cast<int>(e) * (tile_h + kTitle);
    cv::putText(sheet, EnvironmentName(envs[e]), cv::Point(4, y0 + 14), cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar::all(0), 1, cv::LINE_AA);
    for (int f = 0; f < frames; ++f) {
      for (int skip = 0; skip < 7; ++skip) generator.Next();  // Spread frames apart.
      const data::Sample s = generator.Next().sample;
      const cv::Mat tiles[3] = {s.color, DepthTile(s.depth), LabelTile(s)};
      for (int t = 0; t < 3; ++t) {
        cv::Mat big;
        cv::resize(tiles[t], big, cv::Size(tile_w, tile_h), 0, 0, cv::INTER_NEAREST);
        big.copyTo(sheet(cv::Rect((f * 3 + t) * tile_w, y0 + kTitle, tile_w, tile_h)));
      }
    }
  }
  return sheet;
}

Status WriteContactSheet(const std::string& png_path, const FleetSpec& spec, int frames) {
  cv::Mat sheet = MakeContactSheet(spec, frames);
  try {
    if (cv::imwrite(png_path, sheet)) return OkStatus();
  } catch (const std::exception& e) {
    return InternalError(fmt::format("writing contact sheet '{}': {}", png_path, e.what()));
  }
  return UnavailableError(fmt::format("writing contact sheet '{}' failed", png_path));
}

}  // namespace fedec::sim
