#include "robot/nav/traversability_map.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {

TraversabilityMap::TraversabilityMap(const GridSpec& spec, double unknown_mu)
    : spec_(spec), unknown_mu_(unknown_mu) {
  CHECK_GT(spec.cols, 0);
  CHECK_GT(spec.rows, 0);
  CHECK_GT(spec.resolution_m, 0.0);
  CHECK(unknown_mu >= 0 && unknown_mu <= 1) << unknown_mu;
  const size_t n = static_cast<size_t>(spec.cols) * static_cast<size_t>(spec.rows);
  values_.assign(n, unknown_mu);
  observed_.assign(n, 0);
}

int TraversabilityMap::Index(int col, int row) const {
  DCHECK(col >= 0 && col < spec_.cols && row >= 0 && row < spec_.rows);
  return row * spec_.cols + col;
}

void TraversabilityMap::SetCell(int col, int row, double mu) {
  CHECK(col >= 0 && col < spec_.cols && row >= 0 && row < spec_.rows)
      << "cell (" << col << ", " << row << ")";
  values_[Index(col, row)] = std::clamp(mu, 0.0, 1.0);
  observed_[Index(col, row)] |= 1;
}

bool TraversabilityMap::CellOf(double x_m, double y_m, int* col, int* row) const {
  const double fx = (x_m - spec_.origin_x_m) / spec_.resolution_m;
  const double fy = (y_m - spec_.origin_y_m) / spec_.resolution_m;
  if (!(fx >= 0 && fy >= 0 && fx < spec_.cols && fy < spec_.rows)) return false;
  *col = static_cast<int>(fx);
  *row = static_cast<int>(fy);
  return true;
}

Eigen::Vector2d TraversabilityMap::CellCenter(int col, int row) const {
  return {spec_.origin_x_m + (col + 0.5) * spec_.resolution_m,
          spec_.origin_y_m + (row + 0.5) * spec_.resolution_m};
}

double TraversabilityMap::ValueOrPrior(int col, int row) const {
  if (col < 0 || row < 0 || col >= spec_.cols || row >= spec_.rows) return unknown_mu_;
  return values_[Index(col, row)];
}

MuSample TraversabilityMap::Sample(double x_m, double y_m) const {
  // Continuous cell coordinates with integer values at cell centres.
  const double gx = (x_m - spec_.origin_x_m) / spec_.resolution_m - 0.5;
  const double gy = (y_m - spec_.origin_y_m) / spec_.resolution_m - 0.5;
  if (!(gx > -1 && gy > -1 && gx < spec_.cols && gy < spec_.rows)) {
    return {unknown_mu_, Eigen::Vector2d::Zero()};
  }
  const int c0 = static_cast<int>(std::floor(gx));
  const int r0 = static_cast<int>(std::floor(gy));
  const double tx = gx - c0;
  const double ty = gy - r0;
  const double v00 = ValueOrPrior(c0, r0), v10 = ValueOrPrior(c0 + 1, r0);
  const double v01 = ValueOrPrior(c0, r0 + 1), v11 = ValueOrPrior(c0 + 1, r0 + 1);
  MuSample s;
  s.mu = (1 - ty) * ((1 - tx) * v00 + tx * v10) + ty * ((1 - tx) * v01 + tx * v11);
  s.gradient_per_m.x() = ((1 - ty) * (v10 - v00) + ty * (v11 - v01)) / spec_.resolution_m;
  s.gradient_per_m.y() = ((1 - tx) * (v01 - v00) + tx * (v11 - v10)) / spec_.resolution_m;
  return s;
}

void TraversabilityMap::FillDisk(double x_m, double y_m, double radius_m, double mu) {
  for (int row = 0; row < spec_.rows; ++row) {
    for (int col = 0; col < spec_.cols; ++col) {
      if ((CellCenter(col, row) - Eigen::Vector2d(x_m, y_m)).norm() <= radius_m) {
        SetCell(col, row, mu);
      }
    }
  }
}

TraversabilityMap TraversabilityMap::Crop(double x_m, double y_m, double half_size_m) const {
  const double res = spec_.resolution_m;
  const int c0 =
      std::max(0, static_cast<int>(std::floor((x_m - half_size_m - spec_.origin_x_m) / res)));
  const int r0 =
      std::max(0, static_cast<int>(std::floor((y_m - half_size_m - spec_.origin_y_m) / res)));
  const int c1 = std::min(
      spec_.cols, static_cast<int>(std::ceil((x_m + half_size_m - spec_.origin_x_m) / res)));
  const int r1 = std::min(
      spec_.rows, static_cast<int>(std::ceil((y_m + half_size_m - spec_.origin_y_m) / res)));
  CHECK(c0 < c1 && r0 < r1) << "window at (" << x_m << ", " << y_m << ") misses the grid";
  GridSpec window{spec_.origin_x_m + c0 * res, spec_.origin_y_m + r0 * res, res, c1 - c0, r1 - r0};
  TraversabilityMap out(window, unknown_mu_);
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) {
      if (observed(c, r)) out.SetCell(c - c0, r - r0, cell(c, r));
      if (elevated(c, r)) out.MarkElevated(c - c0, r - r0);
    }
  }
  return out;
}

TraversabilityMap TraversabilityMap::Inflated(double radius_m, double blur_m) const {
  // In cells, with a little slack so that a radius of exactly k cells includes them.
  const double radius_cells = radius_m / spec_.resolution_m + 1e-9;
  const int reach = static_cast<int>(std::floor(radius_cells));
  std::vector<std::pair<int, int>> disk;
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      if (std::hypot(dx, dy) <= radius_cells) disk.emplace_back(dx, dy);
    }
  }
  TraversabilityMap eroded = *this;
  for (int row = 0; row < spec_.rows; ++row) {
    for (int col = 0; col < spec_.cols; ++col) {
      double lowest = 1.0;
      bool any = false;
      for (const auto& [dx, dy] : disk) {
        const int c = col + dx, r = row + dy;
        if (c < 0 || r < 0 || c >= spec_.cols || r >= spec_.rows || !observed(c, r)) continue;
        lowest = std::min(lowest, cell(c, r));
        any = true;
      }
      if (any) eroded.SetCell(col, row, lowest);
    }
  }
  const int half = static_cast<int>(std::floor(blur_m / spec_.resolution_m + 1e-9));
  if (half <= 0) return eroded;
  TraversabilityMap blurred = eroded;
  for (int row = 0; row < spec_.rows; ++row) {
    for (int col = 0; col < spec_.cols; ++col) {
      if (!eroded.observed(col, row)) continue;
      double sum = 0;
      int n = 0;
      for (int r = std::max(0, row - half); r <= std::min(spec_.rows - 1, row + half); ++r) {
        for (int c = std::max(0, col - half); c <= std::min(spec_.cols - 1, col + half); ++c) {
          sum += eroded.cell(c, r);
          ++n;
        }
      }
      blurred.SetCell(col, row, sum / n);
    }
  }
  return blurred;
}

}  // namespace fedec::robot::nav
