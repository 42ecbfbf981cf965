#include "robot/nav/stall_recovery.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "common/base/check.h"
#include "robot/nav/grid_dijkstra.h"

namespace fedec::robot::nav {
namespace {

Eigen::Vector2d Along(const State& s, double heading_rad, double d_m) {
  return {s.x_m + d_m * std::cos(heading_rad), s.y_m + d_m * std::sin(heading_rad)};
}

}  // namespace

bool Clear(const TraversabilityMap& clearance, const Eigen::Vector2d& p, double clear_mu) {
  int col = 0, row = 0;
  if (!clearance.CellOf(p.x(), p.y(), &col, &row)) return false;
  const double mu =
      clearance.observed(col, row) ? clearance.cell(col, row) : clearance.unknown_mu();
  return mu >= clear_mu;
}

std::optional<EscapePath> PlanEscape(const State& s, const Eigen::Vector2d& goal_m,
                                     double reached_m, const TraversabilityMap& clearance,
                                     const StallRecoveryOptions& options) {
  const GridSpec& g = clearance.spec();
  int robot_col = 0, robot_row = 0;
  if (!clearance.CellOf(s.x_m, s.y_m, &robot_col, &robot_row)) return std::nullopt;
  const int robot = robot_row * g.cols + robot_col;
  const int n = g.cols * g.rows;
  std::vector<double> mu(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int c = i % g.cols, r = i / g.cols;
    mu[i] = std::clamp(clearance.observed(c, r) ? clearance.cell(c, r) : clearance.unknown_mu(),
                       0.0, 1.0);
  }
  // Dijkstra from every clear cell of the goal circle out to the robot's cell.
  std::vector<int> sources;
  int goal_col = 0, goal_row = 0;
  clearance.CellOf(goal_m.x(), goal_m.y(), &goal_col, &goal_row);  // Clamped when off.
  const int reach = static_cast<int>(std::ceil(reached_m / g.resolution_m));
  for (int r = std::max(0, goal_row - reach); r <= std::min(g.rows - 1, goal_row + reach); ++r) {
    for (int c = std::max(0, goal_col - reach); c <= std::min(g.cols - 1, goal_col + reach); ++c) {
      const int i = r * g.cols + c;
      if (mu[i] < options.clear_mu || (clearance.CellCenter(c, r) - goal_m).norm() >= reached_m)
        continue;
      sources.push_back(i);
    }
  }
  const auto through = [&](int i, double v, int j, bool diagonal) {
    // The robot's own cell may be tight.
    if (mu[j] < options.clear_mu && j != robot) return std::numeric_limits<double>::infinity();
    const double length = g.resolution_m * (diagonal ? std::sqrt(2.0) : 1.0);
    const double edge = length * (1 + options.traversability_per_m * (1 - 0.5 * (mu[i] + mu[j])));
    return v + edge;
  };
  std::vector<double> value(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  GridDijkstra(
      g.cols, g.rows, sources, through, [&](int i, double) { return i == robot; }, &value, &parent);
  if (!std::isfinite(value[robot])) return std::nullopt;
  EscapePath e;
  e.value = value[robot];
  for (int i = parent[robot]; i >= 0; i = parent[i]) {
    e.points.push_back(clearance.CellCenter(i % g.cols, i / g.cols));
  }
  if (e.points.empty()) return std::nullopt;
  return e;
}

StallRecovery::StallRecovery(const StallRecoveryOptions& options, const ControlLimits& limits,
                             double dt_s)
    : options_(options), limits_(limits), dt_s_(dt_s) {
  CHECK_GT(dt_s, 0);
  window_steps_ = std::max(1, static_cast<int>(std::lround(options.window_s / dt_s)));
}

void StallRecovery::Observe(const State& s) {
  recent_.emplace_back(s.x_m, s.y_m);
  while (static_cast<int>(recent_.size()) > window_steps_ + 1) recent_.pop_front();
}

bool StallRecovery::Stalled() const {
  if (!options_.enabled || active_ || recoveries_ >= options_.max_recoveries) return false;
  if (static_cast<int>(recent_.size()) <= window_steps_) return false;
  return (recent_.back() - recent_.front()).norm() < options_.stall_m;
}

bool StallRecovery::Start(const State& s, const Eigen::Vector2d& goal_m, double reached_m,
                          const TraversabilityMap& clearance) {
  recent_.clear();
  std::optional<EscapePath> e = PlanEscape(s, goal_m, reached_m, clearance, options_);
  if (!e) return false;
  active_ = true;
  steps_ = 0;
  path_ = std::move(e->points);
  next_point_ = 0;
  driven_m_ = 0;
  last_ = {s.x_m, s.y_m};
  from_ = last_;
  ++recoveries_;
  return true;
}

std::optional<Control> StallRecovery::Next(const State& s, const TraversabilityMap& clearance,
                                           const CostToGo& guide) {
  if (!active_) return std::nullopt;
  const Eigen::Vector2d at(s.x_m, s.y_m);
  driven_m_ += (at - last_).norm();
  last_ = at;
  constexpr double kPassedM = 0.3;
  while (next_point_ < path_.size() && (path_[next_point_] - at).norm() < kPassedM) ++next_point_;
  size_t target = next_point_;
  while (target + 1 < path_.size() && (path_[target] - at).norm() < options_.pursuit_m) ++target;
  const double error =
      next_point_ < path_.size()
          ? WrapAngle(std::atan2(path_[target].y() - at.y(), path_[target].x() - at.x()) -
                      s.heading_rad)
          : 0.0;
  const bool blocked =
      !Clear(clearance, Along(s, s.heading_rad, options_.look_ahead_m), options_.clear_mu);
  const bool past_the_stall = driven_m_ >= options_.min_drive_m &&
                              guide.Sample(at.x(), at.y()).value <
                                  guide.Sample(from_.x(), from_.y()).value - options_.min_gain;
  const bool done = ++steps_ * dt_s_ > options_.max_recovery_s + 1e-9 ||
                    driven_m_ >= options_.drive_m || next_point_ >= path_.size() ||
                    past_the_stall ||
                    (blocked && std::abs(error) < 0.1);  // Facing the path, blocked anyway.
  if (done) {
    active_ = false;
    recent_.clear();
    return std::nullopt;
  }
  const double w = limits_.omega_max_rad_per_s;
  if (blocked || std::abs(error) > options_.turn_in_place_rad) {
    return Control{0, std::clamp(error / dt_s_, -w, w)};
  }
  return Control{limits_.v_max_m_per_s, std::clamp(options_.heading_gain_per_s * error, -w, w)};
}

}  // namespace fedec::robot::nav
