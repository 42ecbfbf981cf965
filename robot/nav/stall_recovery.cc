#include "robot/nav/stall_recovery.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/base/check.h"

namespace fedec::robot::nav {
namespace {

Eigen::Vector2d Along(const State& s, double heading_rad, double d_m) {
  return {s.x_m + d_m * std::cos(heading_rad), s.y_m + d_m * std::sin(heading_rad)};
}

}  // namespace

bool Clear(const TraversabilityMap& clearance, const Eigen::Vector2d& p, double clear_mu) {
  int col = 0, row = 0;
  if (!clearance.CellOf(p.x(), p.y(), &col, &row)) return false;
  const double mu = clearance.observed(col, row) ? clearance.cell(col, row)
                                                 : clearance.unknown_mu();
  return mu >= clear_mu;
}

std::optional<EscapeHeading> ChooseEscape(const State& s, const Eigen::Vector2d& goal_m,
                                          double reached_m, const TraversabilityMap& clearance,
                                          const CostToGo& guide,
                                          const StallRecoveryOptions& options) {
  CHECK_GT(options.directions, 0);
  const double step_m = clearance.spec().resolution_m;
  const double here = guide.Sample(s.x_m, s.y_m).value;
  std::optional<EscapeHeading> best;
  double best_score = here - options.min_gain;
  for (int i = 0; i < options.directions; ++i) {
    const double heading = WrapAngle(s.heading_rad + 2 * std::numbers::pi * i / options.directions);
    EscapeHeading e{heading, 0, here};
    for (double d = step_m; d <= options.probe_m + 1e-9; d += step_m) {
      const Eigen::Vector2d p = Along(s, heading, d);
      if (!Clear(clearance, p, options.clear_mu)) break;
      e.free_m = d;
      const double value = (p - goal_m).norm() < reached_m ? 0.0 : guide.Sample(p.x(), p.y()).value;
      e.best_value = std::min(e.best_value, value);
    }
    if (e.free_m < options.min_free_m) continue;
    const double score =
        e.best_value + options.turn_cost_per_rad * std::abs(WrapAngle(heading - s.heading_rad));
    if (score < best_score) {
      best_score = score;
      best = e;
    }
  }
  return best;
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
                          const TraversabilityMap& clearance, const CostToGo& guide) {
  recent_.clear();
  const std::optional<EscapeHeading> e =
      ChooseEscape(s, goal_m, reached_m, clearance, guide, options_);
  if (!e) return false;
  active_ = true;
  turned_ = false;
  steps_ = 0;
  heading_rad_ = e->heading_rad;
  from_ = {s.x_m, s.y_m};
  ++recoveries_;
  return true;
}

std::optional<Control> StallRecovery::Next(const State& s, const TraversabilityMap& clearance) {
  if (!active_) return std::nullopt;
  const double error = WrapAngle(heading_rad_ - s.heading_rad);
  if (!turned_ && std::abs(error) < options_.heading_tolerance_rad) turned_ = true;
  const double omega =
      std::clamp(error / dt_s_, -limits_.omega_max_rad_per_s, limits_.omega_max_rad_per_s);
  const bool out_of_time = ++steps_ * dt_s_ > options_.max_recovery_s + 1e-9;
  const bool far_enough = (Eigen::Vector2d(s.x_m, s.y_m) - from_).norm() >= options_.drive_m;
  const bool blocked = turned_ && !Clear(clearance, Along(s, s.heading_rad, options_.look_ahead_m),
                                         options_.clear_mu);
  if (out_of_time || far_enough || blocked) {
    active_ = false;
    recent_.clear();
    return std::nullopt;
  }
  if (!turned_) return Control{0, omega};
  return Control{limits_.v_max_m_per_s, omega};
}

}  // namespace fedec::robot::nav
