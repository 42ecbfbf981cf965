#include "tests/common/models/memory_source.h"

namespace fedec::models::testing {

data::Sample WayfastSample(int h, int w, bool bright_right) {
  data::Sample s;
  s.color = cv::Mat(h, w, CV_8UC3, cv::Scalar(20, 40, 60));
  s.depth = cv::Mat(h, w, CV_16UC1, cv::Scalar(2000));
  s.path = cv::Mat::zeros(h, w, CV_8UC1);
  s.mu = cv::Mat::zeros(h, w, CV_8UC1);
  s.nu = cv::Mat::zeros(h, w, CV_8UC1);
  const int c0 = bright_right ? w / 2 : 0, c1 = bright_right ? w : w / 2;
  s.color(cv::Rect(c0, 0, c1 - c0, h)).setTo(cv::Scalar(200, 220, 240));
  s.path(cv::Rect(0, h / 2, w, h - h / 2)).setTo(255);
  for (int r = h / 2; r < h; ++r) {
    for (int c = 0; c < w; ++c) s.mu.at<uint8_t>(r, c) = (c >= c0 && c < c1) ? 200 : 50;
  }
  return s;
}

data::Sample BadgrSample(int h, int w, int horizon, bool bright) {
  data::Sample s;
  s.color = cv::Mat(h, w, CV_8UC3, bright ? cv::Scalar(230, 230, 230) : cv::Scalar(30, 30, 30));
  for (int t = 0; t < horizon; ++t) {
    s.actions.push_back({1.0f + 0.25f * ((t % 3) - 1), 0.5f * ((t % 2) ? 1.0f : -1.0f)});
    s.collision.push_back(bright && t >= 3 ? 1 : 0);
    s.done.push_back(!bright && t >= 6 ? 1 : 0);
  }
  return s;
}

}  // namespace fedec::models::testing
