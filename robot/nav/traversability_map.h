// TraversabilityMap: a 2-D grid over the ground of the local ENU frame holding mu_hat,
// the predicted traversability in [0, 1] (1 = drives as commanded, 0 = impassable), as
// the planner's cost reads it.
//
// Geometry: cell (col, row) covers x in [origin_x + col res, origin_x + (col + 1) res) and
// y likewise with row; its value sits at the cell centre. Lookup interpolates bilinearly
// between the four nearest centres, so mu_hat is continuous and piecewise bilinear with a
// gradient almost everywhere. Cells never observed hold the prior (`unknown_mu`, 0.5 by
// default: as likely traversable as not), and so does every point off the grid (with a
// zero gradient there).
//
// Thread-safety: a value type; concurrent const use is safe, mutation is not.
#ifndef FEDEC_ROBOT_NAV_TRAVERSABILITY_MAP_H_
#define FEDEC_ROBOT_NAV_TRAVERSABILITY_MAP_H_

#include <vector>

#include "Eigen/Core"

namespace fedec::robot::nav {

struct GridSpec {
  double origin_x_m = 0;  // The lower-left corner of cell (0, 0).
  double origin_y_m = 0;
  double resolution_m = 0.1;
  int cols = 0;  // Along x.
  int rows = 0;  // Along y.
};

// The value of a lookup and its gradient (per metre).
struct MuSample {
  double mu = 0;
  Eigen::Vector2d gradient_per_m = Eigen::Vector2d::Zero();
};

class TraversabilityMap {
 public:
  static constexpr double kDefaultUnknownMu = 0.5;

  // REQUIRES: spec.cols, spec.rows > 0, spec.resolution_m > 0, unknown_mu in [0, 1].
  explicit TraversabilityMap(const GridSpec& spec, double unknown_mu = kDefaultUnknownMu);

  const GridSpec& spec() const { return spec_; }
  double unknown_mu() const { return unknown_mu_; }

  // The stored value of a cell; REQUIRES: the cell is on the grid.
  double cell(int col, int row) const { return values_[Index(col, row)]; }
  bool observed(int col, int row) const { return (observed_[Index(col, row)] & 1) != 0; }
  // Stores mu (clamped to [0, 1]) and marks the cell observed.
  void SetCell(int col, int row, double mu);
  // Whether something above the ground was seen in the cell (ground_projection.h keeps such
  // cells at their lowest value). REQUIRES: the cell is on the grid.
  bool elevated(int col, int row) const { return (observed_[Index(col, row)] & 2) != 0; }
  void MarkElevated(int col, int row) { observed_[Index(col, row)] |= 2; }

  // The cell containing a point; false when the point is off the grid.
  bool CellOf(double x_m, double y_m, int* col, int* row) const;
  Eigen::Vector2d CellCenter(int col, int row) const;

  // Bilinear mu_hat at a point and its gradient.
  MuSample Sample(double x_m, double y_m) const;

  // Sets every cell whose centre lies within radius_m of (x, y) to mu.
  void FillDisk(double x_m, double y_m, double radius_m, double mu);

  // The cells within half_size_m of (x, y) (a square window aligned with this grid's cells,
  // clipped to it), values and observed flags kept. The planner reads a window around the
  // robot so that inflating it costs the same however big the world is.
  // REQUIRES: the window overlaps the grid.
  TraversabilityMap Crop(double x_m, double y_m, double half_size_m) const;

  // The map the planner should read: each cell takes the lowest mu within `radius_m` of its
  // centre (so that the robot's centre keeps its half-width away from bad ground), then a
  // box blur of half-width `blur_m` spreads the edges so that the cost has a gradient
  // ahead of them. Unknown cells stay unknown.
  TraversabilityMap Inflated(double radius_m, double blur_m) const;

 private:
  int Index(int col, int row) const;
  double ValueOrPrior(int col, int row) const;

  GridSpec spec_;
  double unknown_mu_;
  std::vector<double> values_;
  std::vector<unsigned char> observed_;  // Bit 0: observed; bit 1: elevated.
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_TRAVERSABILITY_MAP_H_
