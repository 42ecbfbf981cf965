#include "robot/nav/collision_memory.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {
namespace {

GridSpec Around(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const CollisionMemoryOptions& o) {
  CHECK_GT(o.cell_m, 0.0);
  CHECK_GE(o.margin_m, 0.0);
  const Eigen::Vector2d lo = a.cwiseMin(b).array() - o.margin_m;
  const Eigen::Vector2d hi = a.cwiseMax(b).array() + o.margin_m;
  const double side_m = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const int cells = std::max(1, static_cast<int>(std::ceil(side_m / o.cell_m)));
  return {lo.x(), lo.y(), o.cell_m, cells, cells};
}

}  // namespace

CollisionMemory::CollisionMemory(const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                                 const CollisionMemoryOptions& options)
    : goal_(goal_m),
      grid_(Around(start_m, goal_m, options), /*unknown_mu=*/1.0),
      hits_to_block_(options.hits_to_block),
      hits_(static_cast<size_t>(grid_.spec().cols) * static_cast<size_t>(grid_.spec().rows), 0) {
  CHECK_GE(options.hits_to_block, 1);
  guide_options_.resolution_m = options.cell_m;
  guide_options_.metric = GuideMetric::kWeightedLength;
  guide_options_.goal_radius_m = options.goal_radius_m;
}

bool CollisionMemory::MarkBlocked(double x_m, double y_m) {
  int c = 0, r = 0;
  if (!grid_.CellOf(x_m, y_m, &c, &r) || grid_.cell(c, r) < 0.5) return false;
  grid_.SetCell(c, r, 0.0);
  ++blocked_cells_;
  guide_.reset();
  return true;
}

int CollisionMemory::Observe(std::span<const Eigen::Vector2d> points_m) {
  std::vector<size_t> cells;
  cells.reserve(points_m.size());
  for (const Eigen::Vector2d& q : points_m) {
    int c = 0, r = 0;
    if (grid_.CellOf(q.x(), q.y(), &c, &r)) {
      cells.push_back(static_cast<size_t>(r) * static_cast<size_t>(grid_.spec().cols) +
                      static_cast<size_t>(c));
    }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  int blocked = 0;
  const size_t cols = static_cast<size_t>(grid_.spec().cols);
  for (size_t k : cells) {
    if (++hits_[k] < hits_to_block_) continue;
    const int c = static_cast<int>(k % cols), r = static_cast<int>(k / cols);
    if (grid_.cell(c, r) < 0.5) continue;
    grid_.SetCell(c, r, 0.0);
    ++blocked_cells_;
    ++blocked;
    guide_.reset();
  }
  return blocked;
}

bool CollisionMemory::Clear(double x_m, double y_m) {
  int c = 0, r = 0;
  if (!grid_.CellOf(x_m, y_m, &c, &r)) return false;
  hits_[static_cast<size_t>(r) * static_cast<size_t>(grid_.spec().cols) + static_cast<size_t>(c)] =
      0;
  if (grid_.cell(c, r) >= 0.5) return false;
  grid_.SetCell(c, r, 1.0);  // Reads as never marked: mu 1 is the grid's prior.
  --blocked_cells_;
  guide_.reset();
  return true;
}

bool CollisionMemory::blocked(double x_m, double y_m) const {
  int c = 0, r = 0;
  return grid_.CellOf(x_m, y_m, &c, &r) && grid_.cell(c, r) < 0.5;
}

const CostToGo& CollisionMemory::Guide() {
  if (!guide_) guide_.emplace(grid_, goal_, guide_options_);
  return *guide_;
}

}  // namespace fedec::robot::nav
