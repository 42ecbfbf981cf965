#include "robot/nav/sampling_planner.h"

#include <string>

#include "common/base/check.h"

namespace fedec::robot::nav {

SamplingPlanner::SamplingPlanner(const SamplingOptions& options)
    : options_(options), rng_(options.seed) {
  CHECK_GT(options.horizon_steps, 0);
  CHECK_GT(options.noise_knot_steps, 0);
  CHECK_GE(options.random_samples, 0);
}

ControlSequence SamplingPlanner::Perturbed(const ControlSequence& base) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const int n = options_.horizon_steps, step = options_.noise_knot_steps;
  const int knots = n / step + 2;
  std::vector<Control> noise(knots);
  for (Control& c : noise) {
    c = {options_.noise_v_m_per_s * unit(rng_), options_.noise_omega_rad_per_s * unit(rng_)};
  }
  ControlSequence out(n);
  for (int k = 0; k < n; ++k) {
    const int i = k / step;
    const double t = static_cast<double>(k % step) / step;
    out[k] = Clamp({base[k].v_m_per_s + (1 - t) * noise[i].v_m_per_s + t * noise[i + 1].v_m_per_s,
                    base[k].omega_rad_per_s + (1 - t) * noise[i].omega_rad_per_s +
                        t * noise[i + 1].omega_rad_per_s},
                   options_.limits);
  }
  return out;
}

std::vector<ControlSequence> SamplingPlanner::Candidates(const State& start,
                                                         const Eigen::Vector2d& goal_m) {
  const int n = options_.horizon_steps;
  std::vector<ControlSequence> out = ArcCandidates(n, options_.limits, options_.arc_fractions);
  ControlLimits half = options_.limits;
  half.v_max_m_per_s *= 0.5;
  for (ControlSequence& c : ArcCandidates(n, half, options_.arc_fractions)) {
    out.push_back(std::move(c));
  }
  // Standing still and turning on the spot: when every moving candidate collides (the
  // robot close in front of a wall), one that does not must exist.
  ControlLimits still = options_.limits;
  still.v_max_m_per_s = 0;
  for (ControlSequence& c : ArcCandidates(n, still, options_.arc_fractions)) {
    out.push_back(std::move(c));
  }
  out.push_back(TowardGoal(start, goal_m, n, options_.limits, options_.traction, options_.dt_s));
  const ControlSequence base = previous_ ? ShiftedByOneStep(*previous_) : out.back();
  if (previous_) out.push_back(base);
  for (int i = 0; i < options_.random_samples; ++i) out.push_back(Perturbed(base));
  return out;
}

StatusOr<SamplingPlan> SamplingPlanner::Plan(const State& start, const Control& current,
                                             const Eigen::Vector2d& goal_m,
                                             const CollisionScorer& scorer) {
  const std::vector<ControlSequence> candidates = Candidates(start, goal_m);
  std::vector<double> p(candidates.size(), 0.0);
  Status s = scorer(start, candidates, p);
  if (!s.ok())
    return s.WithContext("scoring " + std::to_string(candidates.size()) +
                         " candidate action sequences");
  const TrajectoryCost cost(options_.weights, goal_m, nullptr, options_.horizon_steps);
  SamplingPlan plan;
  plan.candidates = static_cast<int>(candidates.size());
  int best = -1;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!(p[i] >= 0 && p[i] <= 1)) {
      return InternalError("collision scorer returned p = " + std::to_string(p[i]) +
                           " for candidate " + std::to_string(i) + " (must be in [0, 1])");
    }
    std::vector<State> states = Rollout(start, candidates[i], options_.traction, options_.dt_s);
    const double score =
        cost.Total(states, candidates[i], current) + options_.collision_weight * p[i];
    if (best < 0 || score < plan.score) {
      best = static_cast<int>(i);
      plan.score = score;
      plan.p_collision = p[i];
      plan.trajectory = std::move(states);
    }
  }
  plan.controls = candidates[best];
  plan.first = plan.controls.front();
  previous_ = plan.controls;
  return plan;
}

}  // namespace fedec::robot::nav
