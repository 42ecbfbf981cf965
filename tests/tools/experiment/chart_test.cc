#include "tools/experiment/chart.h"

#include <unistd.h>

#include <filesystem>

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"

namespace fedec::experiment {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "-" + name))
      .string();
}

TEST(NiceTicks, StepsOfOneTwoOrFiveTimesAPowerOfTen) {
  const std::vector<double> tenths = NiceTicks(0, 1, 5);
  ASSERT_EQ(tenths.size(), 6u);
  for (size_t i = 0; i < tenths.size(); ++i) EXPECT_NEAR(tenths[i], 0.2 * i, 1e-12);
  EXPECT_EQ(NiceTicks(3, 27, 5), (std::vector<double>{5, 10, 15, 20, 25}));
  EXPECT_TRUE(NiceTicks(1, 1, 5).empty());
}

TEST(Charts, WriteAPngOfTheCanvasSizeThatIsNotBlank) {
  const std::string path = TempPath("line.png");
  LineChart c;
  c.title = "t";
  c.series.push_back({"a", {1, 2, 3}, {0.5, 0.4, 0.45}, PaletteColor(0), true});
  c.reference_y = 0.42;
  ASSERT_TRUE(WriteLineChart(path, c).ok());
  cv::Mat m = cv::imread(path);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.cols, 960);
  EXPECT_EQ(m.rows, 560);
  // The series colour (BGR 180, 119, 31) is drawn somewhere.
  cv::Mat mask;
  cv::inRange(m, cv::Scalar(170, 110, 20), cv::Scalar(190, 130, 40), mask);
  EXPECT_GT(cv::countNonZero(mask), 50);
  std::filesystem::remove(path);
}

TEST(Charts, RejectEmptyChartsAndUnwritablePaths) {
  EXPECT_FALSE(WriteLineChart(TempPath("empty.png"), LineChart{}).ok());
  EXPECT_FALSE(WriteScatterChart(TempPath("empty.png"), ScatterChart{}).ok());
  BarChart bars{"t", "y", {"a"}, {1.0}, {}};
  EXPECT_TRUE(WriteBarChart(TempPath("bar.png"), bars).ok());
  EXPECT_FALSE(WriteBarChart("/nonexistent-dir/x.png", bars).ok());
  std::filesystem::remove(TempPath("bar.png"));
}

}  // namespace
}  // namespace fedec::experiment
