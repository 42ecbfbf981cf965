#include "tools/experiment/chart.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fmt/format.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace fedec::experiment {
namespace {

constexpr int kWidth = 960, kHeight = 560;
constexpr int kLeft = 90, kRight = 230, kTop = 50, kBottom = 70;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);

cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // A non-empty range with a margin of 5 % on each side.
  void Finish(bool from_zero) {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (from_zero) lo = std::min(lo, 0.0);
    if (hi - lo < 1e-12) hi = lo + (std::abs(lo) > 0 ? std::abs(lo) * 0.1 : 1);
    const double pad = (hi - lo) * 0.05;
    if (!from_zero || lo < 0) lo -= pad;
    hi += pad;
  }
};

// Maps data coordinates into the plot area of the canvas.
struct Frame {
  Range x, y;
  cv::Point At(double vx, double vy) const {
    const double fx = (vx - x.lo) / (x.hi - x.lo), fy = (vy - y.lo) / (y.hi - y.lo);
    return cv::Point(
        kLeft + static_cast<int>(std::lround(fx * (kWidth - kLeft - kRight))),
        kHeight - kBottom - static_cast<int>(std::lround(fy * (kHeight - kTop - kBottom))));
  }
};

std::string TickText(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) return fmt::format("{:.2g}", v);
  return fmt::format("{:.4g}", v);
}

void Text(cv::Mat& m, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& color = kInk, int thickness = 1) {
  cv::putText(m, s, at, kFont, scale, color, thickness, cv::LINE_AA);
}

int TextWidth(const std::string& s, double scale = 0.45) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline).width;
}

cv::Mat Canvas(const std::string& title) {
  cv::Mat m(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(m, title, cv::Point(kLeft, 22), 0.6, kInk, 1);
  return m;
}

void DrawAxes(cv::Mat& m, const Frame& f, const std::string& x_label, const std::string& y_label,
              bool x_ticks = true, bool integer_x = false) {
  const cv::Point origin(kLeft, kHeight - kBottom);
  for (double t : NiceTicks(f.y.lo, f.y.hi, 6)) {
    const cv::Point p = f.At(f.x.lo, t);
    cv::line(m, p, cv::Point(kWidth - kRight, p.y), kGrid, 1);
    const std::string s = TickText(t);
    Text(m, s, cv::Point(kLeft - 8 - TextWidth(s), p.y + 4));
  }
  if (x_ticks) {
    for (double t : NiceTicks(f.x.lo, f.x.hi, 8)) {
      if (integer_x && t != std::round(t)) continue;
      const cv::Point p = f.At(t, f.y.lo);
      cv::line(m, p, cv::Point(p.x, p.y + 5), kInk, 1);
      const std::string s = TickText(t);
      Text(m, s, cv::Point(p.x - TextWidth(s) / 2, p.y + 20));
    }
  }
  cv::line(m, origin, cv::Point(kWidth - kRight, origin.y), kInk, 1);
  cv::line(m, origin, cv::Point(kLeft, kTop), kInk, 1);
  Text(m, x_label, cv::Point((kLeft + kWidth - kRight) / 2 - TextWidth(x_label) / 2, kHeight - 25));
  Text(m, y_label, cv::Point(10, kTop - 8));
}

void DrawMarker(cv::Mat& m, cv::Point p, Marker marker, const cv::Scalar& color, int size) {
  switch (marker) {
    case Marker::kDisc:
      cv::circle(m, p, size, color, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kCross:
      cv::line(m, p + cv::Point(-size, -size), p + cv::Point(size, size), color, 2, cv::LINE_AA);
      cv::line(m, p + cv::Point(-size, size), p + cv::Point(size, -size), color, 2, cv::LINE_AA);
      break;
    case Marker::kSquare:
      cv::rectangle(m, p + cv::Point(-size, -size), p + cv::Point(size, size), color, 2,
                    cv::LINE_AA);
      break;
  }
}

void DrawLegend(cv::Mat& m, const std::vector<LegendEntry>& entries, bool lines) {
  int y = kTop + 10;
  for (const LegendEntry& e : entries) {
    const cv::Scalar c = Bgr(e.color);
    const int x = kWidth - kRight + 20;
    if (lines) cv::line(m, cv::Point(x, y - 4), cv::Point(x + 24, y - 4), c, 2, cv::LINE_AA);
    DrawMarker(m, cv::Point(x + 12, y - 4), e.marker, c, 4);
    Text(m, e.text, cv::Point(x + 32, y));
    y += 22;
  }
}

Status Save(const std::string& path, const cv::Mat& m) {
  try {
    if (!cv::imwrite(path, m)) return InternalError("could not write chart " + path);
  } catch (const cv::Exception& e) {
    return InternalError(fmt::format("writing chart {}: {}", path, e.what()));
  }
  return OkStatus();
}

void DrawDashed(cv::Mat& m, cv::Point a, cv::Point b, const cv::Scalar& color) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  for (double s = 0; s < length; s += 12) {
    const double e = std::min(length, s + 6);
    cv::line(m, a + (b - a) * (s / length), a + (b - a) * (e / length), color, 1, cv::LINE_AA);
  }
}

}  // namespace

Rgb PaletteColor(int index) {
  static const Rgb kPalette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                 {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                 {188, 189, 34},  {23, 190, 207}};
  const int n = static_cast<int>(std::size(kPalette));
  return kPalette[((index % n) + n) % n];
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || count < 1) return ticks;
  const double raw = (hi - lo) / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0 : t);
  }
  return ticks;
}

Status WriteLineChart(const std::string& path, const LineChart& chart) {
  Frame f;
  for (const Series& s : chart.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.y[i])) f.x.Add(s.x[i]), f.y.Add(s.y[i]);
    }
  }
  if (chart.reference_y) f.y.Add(*chart.reference_y);
  if (!std::isfinite(f.x.lo)) return InvalidArgumentError("line chart " + path + " has no data");
  f.x.Finish(false);
  f.y.Finish(false);
  cv::Mat m = Canvas(chart.title);
  DrawAxes(m, f, chart.x_label, chart.y_label, /*x_ticks=*/true, chart.integer_x);
  std::vector<LegendEntry> legend;
  for (const Series& s : chart.series) {
    const cv::Scalar c = Bgr(s.color);
    std::optional<cv::Point> last;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const cv::Point p = f.At(s.x[i], s.y[i]);
      if (last) cv::line(m, *last, p, c, 2, cv::LINE_AA);
      if (s.markers) cv::circle(m, p, 3, c, cv::FILLED, cv::LINE_AA);
      last = p;
    }
    if (!s.name.empty()) legend.push_back({s.name, s.color, Marker::kDisc});  // Unnamed: a band.
  }
  if (chart.reference_y) {
    DrawDashed(m, f.At(f.x.lo, *chart.reference_y), f.At(f.x.hi, *chart.reference_y), kInk);
    legend.push_back({chart.reference_label, Rgb{40, 40, 40}, Marker::kCross});
  }
  DrawLegend(m, legend, /*lines=*/true);
  return Save(path, m);
}

Status WriteScatterChart(const std::string& path, const ScatterChart& chart) {
  if (chart.points.empty()) return InvalidArgumentError("scatter chart " + path + " has no data");
  Frame f;
  for (const ScatterPoint& p : chart.points) f.x.Add(p.x), f.y.Add(p.y);
  f.x.Finish(false);
  f.y.Finish(false);
  // Room for the labels on the right of the points.
  f.x.hi += (f.x.hi - f.x.lo) * 0.3;
  cv::Mat m = Canvas(chart.title);
  DrawAxes(m, f, chart.x_label, chart.y_label);
  for (const ScatterPoint& p : chart.points) {
    const cv::Point at = f.At(p.x, p.y);
    DrawMarker(m, at, p.marker, Bgr(p.color), 6);
    Text(m, p.label, at + cv::Point(9, -6), 0.4);
  }
  DrawLegend(m, chart.legend, /*lines=*/false);
  return Save(path, m);
}

Status WriteBarChart(const std::string& path, const BarChart& chart) {
  if (chart.values.empty() || chart.values.size() != chart.categories.size()) {
    return InvalidArgumentError("bar chart " + path + " needs one value per category");
  }
  Frame f;
  f.y.Add(0);
  for (double v : chart.values) f.y.Add(v);
  f.y.Finish(true);
  f.x.lo = 0;
  f.x.hi = static_cast<double>(chart.values.size());
  cv::Mat m = Canvas(chart.title);
  DrawAxes(m, f, "", chart.y_label, /*x_ticks=*/false);
  for (size_t i = 0; i < chart.values.size(); ++i) {
    const cv::Point a = f.At(static_cast<double>(i) + 0.2, 0);
    const cv::Point b = f.At(static_cast<double>(i) + 0.8, chart.values[i]);
    cv::rectangle(m, cv::Point(a.x, b.y), cv::Point(b.x, a.y),
                  Bgr(PaletteColor(static_cast<int>(i))), cv::FILLED);
    const std::string& name = chart.categories[i];
    Text(m, name, cv::Point((a.x + b.x) / 2 - TextWidth(name) / 2, a.y + 20));
    if (i < chart.value_labels.size()) {
      const std::string& v = chart.value_labels[i];
      Text(m, v, cv::Point((a.x + b.x) / 2 - TextWidth(v, 0.4) / 2, b.y - 6), 0.4);
    }
  }
  return Save(path, m);
}

}  // namespace fedec::experiment
