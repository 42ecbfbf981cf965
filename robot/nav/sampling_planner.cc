#include "robot/nav/sampling_planner.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/base/check.h"
#include "robot/nav/candidate_risk.h"

namespace fedec::robot::nav {

namespace {

Status CheckProbabilities(std::span<const double> p, size_t horizon) {
  for (size_t k = 0; k < p.size(); ++k) {
    if (!(p[k] >= 0 && p[k] <= 1)) {
      return InternalError("collision scorer returned p = " + std::to_string(p[k]) +
                           " for candidate " + std::to_string(k / horizon) + " step " +
                           std::to_string(k % horizon) + " (must be in [0, 1])");
    }
  }
  return OkStatus();
}

}  // namespace

SamplingOptions WithLearntScorerRules(SamplingOptions options) {
  options.risk_neighbours = 8;
  options.memory_p = 0.1;
  options.memory.hits_to_block = 3;
  return options;
}

SamplingPlanner::SamplingPlanner(const SamplingOptions& options)
    : options_(options), rng_(options.seed) {
  CHECK_GT(options.horizon_steps, 0);
  CHECK_GT(options.dt_s, 0.0);
  CHECK_GE(options.random_samples, 0);
  CHECK(options.noise_beta > 0 && options.noise_beta <= 1) << options.noise_beta;
  CHECK_GT(options.temperature, 0.0);
}

ControlSequence SamplingPlanner::Sampled(const ControlSequence& mean, const Control& current) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const double beta = options_.noise_beta;
  ControlSequence out(mean.size());
  Control previous = current;
  for (size_t t = 0; t < mean.size(); ++t) {
    const Control noisy{mean[t].v_m_per_s + options_.noise_v_m_per_s * unit(rng_),
                        mean[t].omega_rad_per_s + options_.noise_omega_rad_per_s * unit(rng_)};
    out[t] = Clamp({beta * noisy.v_m_per_s + (1 - beta) * previous.v_m_per_s,
                    beta * noisy.omega_rad_per_s + (1 - beta) * previous.omega_rad_per_s},
                   options_.limits);
    previous = out[t];
  }
  return out;
}

std::vector<ControlSequence> SamplingPlanner::Candidates(const State& start, const Control& current,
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
  if (best_) out.push_back(ShiftedByOneStep(*best_));
  const ControlSequence mean = mean_ ? ShiftedByOneStep(*mean_) : out.back();
  out.push_back(mean);
  for (int i = 0; i < options_.random_samples; ++i) out.push_back(Sampled(mean, current));
  return out;
}

void SamplingPlanner::Remember(const std::vector<std::vector<State>>& rollouts,
                               std::span<const double> p) {
  const size_t h = static_cast<size_t>(options_.horizon_steps);
  std::vector<Eigen::Vector2d> points;
  for (size_t i = 0; i < rollouts.size(); ++i) {
    for (size_t t = 0; t < h; ++t) {
      if (p[i * h + t] >= options_.memory_p) {
        points.emplace_back(rollouts[i][t].x_m, rollouts[i][t].y_m);
        break;
      }
    }
  }
  memory_->Observe(points);
}

double SamplingPlanner::Score(const ControlSequence& u, const std::vector<State>& states,
                              double p_last, const Control& current,
                              const Eigen::Vector2d& goal_m) {
  const State& end = states.back();
  FieldSample v;
  if (memory_) {
    v = memory_->Guide().Sample(end.x_m, end.y_m);
  } else {
    const Eigen::Vector2d d = Eigen::Vector2d(end.x_m, end.y_m) - goal_m;
    v.value = d.norm();
    if (v.value > 0) v.gradient = d / v.value;
  }
  double heading = 0;
  if (v.gradient.norm() > 1e-9) {
    const double down = std::atan2(-v.gradient.y(), -v.gradient.x());
    heading = 0.5 * (1 - std::cos(end.heading_rad - down));
  }
  double smooth = 0;
  Control previous = current;
  for (const Control& c : u) {
    smooth += std::pow(c.v_m_per_s - previous.v_m_per_s, 2) +
              std::pow(c.omega_rad_per_s - previous.omega_rad_per_s, 2);
    previous = c;
  }
  return options_.collision_weight * p_last + options_.goal_weight * v.value +
         options_.heading_weight * heading + options_.smoothness_weight * smooth;
}

StatusOr<SamplingPlan> SamplingPlanner::Plan(const State& start, const Control& current,
                                             const Eigen::Vector2d& goal_m,
                                             const CollisionScorer& scorer) {
  if (options_.use_memory && (!memory_ || memory_->goal() != goal_m)) {
    memory_.emplace(Eigen::Vector2d(start.x_m, start.y_m), goal_m, options_.memory);
  }
  const std::vector<ControlSequence> candidates = Candidates(start, current, goal_m);
  const size_t h = static_cast<size_t>(options_.horizon_steps);
  std::vector<double> p(candidates.size() * h, 0.0);
  Status s = scorer(start, candidates, p);
  if (!s.ok())
    return s.WithContext("scoring " + std::to_string(candidates.size()) +
                         " candidate action sequences");
  RETURN_IF_ERROR(CheckProbabilities(p, h));
  std::vector<std::vector<State>> rollouts;
  rollouts.reserve(candidates.size());
  for (const ControlSequence& c : candidates) {
    rollouts.push_back(Rollout(start, c, options_.traction, options_.dt_s));
  }
  if (memory_) {
    Remember(rollouts, p);
    memory_->Clear(start.x_m, start.y_m);
  }
  std::vector<double> p_last(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) p_last[i] = p[i * h + h - 1];
  const std::vector<double> risk =
      NeighbourhoodRisk(candidates, p_last, options_.limits, options_.risk_neighbours);
  std::vector<double> j(candidates.size());
  size_t best = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    j[i] = Score(candidates[i], rollouts[i], risk[i], current, goal_m);
    if (j[i] < j[best]) best = i;
  }
  std::vector<double> weights;
  mean_ = MppiMean(candidates, j, options_.temperature, &weights);
  SamplingPlan plan =
      Chosen(start, candidates, std::move(rollouts[best]), best, j, p_last, weights);
  best_ = plan.controls;
  return plan;
}

SamplingPlan SamplingPlanner::Chosen(const State& start,
                                     const std::vector<ControlSequence>& candidates,
                                     std::vector<State> best_rollout, size_t best,
                                     const std::vector<double>& j,
                                     const std::vector<double>& p_last,
                                     const std::vector<double>& weights) const {
  SamplingPlan plan;
  plan.candidates = static_cast<int>(candidates.size());
  plan.blocked_cells = memory_ ? memory_->blocked_cells() : 0;
  if (options_.drive == SamplingDrive::kMppiMean) {
    plan.controls = *mean_;
    plan.trajectory = Rollout(start, plan.controls, options_.traction, options_.dt_s);
    for (size_t i = 0; i < candidates.size(); ++i) {
      plan.score += weights[i] * j[i];
      plan.p_collision += weights[i] * p_last[i];
    }
    plan.chosen = -1;
  } else {
    plan.score = j[best];
    plan.p_collision = p_last[best];
    plan.controls = candidates[best];
    plan.trajectory = std::move(best_rollout);
    plan.chosen = static_cast<int>(best);
  }
  plan.first = plan.controls.front();
  return plan;
}

}  // namespace fedec::robot::nav
