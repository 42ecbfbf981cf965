// Helpers for the data tests: a temporary folder and a deterministic sample.
#ifndef FEDEC_TESTS_COMMON_DATA_TEST_SAMPLES_H_
#define FEDEC_TESTS_COMMON_DATA_TEST_SAMPLES_H_

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/data/sample.h"
#include "gtest/gtest.h"

namespace fedec::data::testing_util {

inline std::string MakeTempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_data_XXXXXX";
  char* dir = mkdtemp(pattern.data());
  EXPECT_NE(dir, nullptr);
  return pattern;
}

inline Sample MakeSample(int seed, bool with_actions, int h = 12, int w = 16) {
  Sample s;
  s.color.create(h, w, CV_8UC3);
  s.depth.create(h, w, CV_16UC1);
  s.path.create(h, w, CV_8UC1);
  s.mu.create(h, w, CV_8UC1);
  s.nu.create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      s.color.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x * 7 + seed), uchar(y * 11), uchar(seed));
      s.depth.at<uint16_t>(y, x) = uint16_t(1000 + 1000 * y + x + seed);
      const bool on_path = y > h / 2 && x > w / 4 && x < 3 * w / 4;
      s.path.at<uchar>(y, x) = on_path ? 255 : 0;
      s.mu.at<uchar>(y, x) = on_path ? uchar(200 + seed % 50) : 0;
      s.nu.at<uchar>(y, x) = on_path ? uchar(150) : 0;
    }
  }
  if (with_actions) {
    s.actions = {{1.0f, 0.0f}, {1.25f, -0.5f}, {0.75f, 1.0f}, {1.0f, 0.0f},
                 {1.0f, 0.0f}, {1.0f, 0.0f},   {1.0f, 0.0f},  {1.0f, 0.0f}};
    s.actions[0][1] = 0.1f * static_cast<float>(seed % 7);
    s.collision = {0, 0, 0, 1, 1, 1, 1, 1};
    s.done = {0, 0, 0, 0, 0, 0, 0, 0};
  }
  return s;
}

inline bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

}  // namespace fedec::data::testing_util

#endif  // FEDEC_TESTS_COMMON_DATA_TEST_SAMPLES_H_
