// Charts for the experiment report, drawn with OpenCV (cv::line, cv::circle, cv::putText)
// into PNG files: a line chart (loss per round per mode, Fig. 3's curves), a scatter chart
// (the embedding picture of Fig. 7) and a bar chart (bytes per codec). No plotting
// library: axes with "nice" ticks, a legend on the right, antialiased strokes.
//
// Thread-safety: pure functions (each call draws its own canvas).
#ifndef FEDEC_TOOLS_EXPERIMENT_CHART_H_
#define FEDEC_TOOLS_EXPERIMENT_CHART_H_

#include <optional>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace fedec::experiment {

// A colour of the chart palette (index taken modulo its size), as BGR bytes.
struct Rgb {
  int r = 0, g = 0, b = 0;
};
Rgb PaletteColor(int index);

struct Series {
  std::string name;  // Empty: no legend entry (e.g. the edges of a band).
  std::vector<double> x;
  std::vector<double> y;  // Same length as x; non-finite values are skipped.
  Rgb color;
  bool markers = true;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::optional<double> reference_y;  // A dashed horizontal line (a target), if set.
  std::string reference_label;
  bool integer_x = true;  // Ticks on whole numbers only (rounds).
};

enum class Marker { kDisc, kCross, kSquare };

struct ScatterPoint {
  double x = 0, y = 0;
  Rgb color;
  Marker marker = Marker::kDisc;
  std::string label;  // Drawn beside the point.
};

struct LegendEntry {
  std::string text;
  Rgb color;
  Marker marker = Marker::kDisc;
};

struct ScatterChart {
  std::string title, x_label, y_label;
  std::vector<ScatterPoint> points;
  std::vector<LegendEntry> legend;
};

struct BarChart {
  std::string title, y_label;
  std::vector<std::string> categories;
  std::vector<double> values;             // One per category, >= 0.
  std::vector<std::string> value_labels;  // Printed above each bar (optional).
};

// Each writes a PNG; errors name the path (an unwritable file, an empty chart).
Status WriteLineChart(const std::string& path, const LineChart& chart);
Status WriteScatterChart(const std::string& path, const ScatterChart& chart);
Status WriteBarChart(const std::string& path, const BarChart& chart);

// Tick positions covering [lo, hi] at a 1/2/5 x 10^k step, about `count` of them.
std::vector<double> NiceTicks(double lo, double hi, int count);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_CHART_H_
