// SamplingPlanner: the planner for action-conditioned models (BADGR), whose prediction is
// a collision probability per step of a candidate action sequence rather than a map, so
// it has no gradient for Gauss-Newton to follow. BADGR plans with MPPI over H = 8
// actions of 0.25 s; so does this planner, with two changes of ours (below).
//
// Each Plan call samples candidate action sequences of `horizon_steps` x `dt_s`, has the
// scorer give each step's cumulative collision probability p_t ("collided at or before
// step t", the label BADGR trains on), and scores
//
//   J = collision_weight * p_H + goal_weight * V(x_H) + heading_weight * h(x_H)
//       + smoothness_weight * sum_t |u_t - u_{t-1}|^2   (u_{-1} = the applied control),
//
// V the cost-to-go to the goal around the collisions remembered so far and h = (1 -
// cos(heading - direction of steepest descent of V)) / 2, which is BADGR's heading-to-
// goal cost with the guide's direction in place of the straight line to the goal.
//
// Sampling (MPPI): the mean is the previous step's MPPI mean shifted by one step (the
// turn toward the goal at the first call); `random_samples` sequences are drawn around it
// with BADGR's smoothed noise, u_t = beta (mean_t + eps_t) + (1 - beta) u_{t-1}, eps ~
// N(0, diag(noise_v^2, noise_omega^2)), clamped to the box; the next mean is the
// exp(-(J - J_min) / temperature) weighted average of every candidate. Besides them,
// structured candidates: straight and constant arcs at full and half speed, standing
// still and turning on the spot (without them a robot close in front of a wall has only
// colliding candidates), the turn toward the goal, and the previous best shifted.
//
// Ours, not BADGR's:
//   1. The sequence driven is the cheapest candidate, not the MPPI mean (`drive`): the
//      weighted mean of the ways round both sides of a post goes through it. Driving the
//      mean, as BADGR does, was measured and collided more with the learnt models
//      (docs/navigation.md, "BADGR models that drive").
//   2. The goal cost is the cost-to-go V over a CollisionMemory (collision_memory.h):
//      a candidate whose p_t reaches `memory_p` is evidence that the state at the end of
//      that step is blocked. With the straight-line distance (or BADGR's heading cost) as
//      the goal cost, the planner stops in front of anything wider than 2 s can get round,
//      even with a perfect collision predictor (docs/navigation.md, "The sampling
//      planner's goal cost"). `use_memory = false` gives the
//      straight-line distance to the goal instead, for comparison.
//   3. With `risk_neighbours` > 0 the collision term uses, in place of a candidate's own
//      p_H, the largest p_H among it and its nearest candidates in action space
//      (candidate_risk.h): the argmin over ~290 candidates otherwise finds the colliding
//      ones a learnt model misjudges. WithLearntScorerRules() sets the rules measured for
//      a learnt model; the defaults are those for a perfect scorer.
//
// The random draws come from a seeded generator, so runs are reproducible.
//
// Thread-safety: not thread-safe; one planner per control loop.
#ifndef FEDEC_ROBOT_NAV_SAMPLING_PLANNER_H_
#define FEDEC_ROBOT_NAV_SAMPLING_PLANNER_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "common/base/statusor.h"
#include "robot/nav/collision_memory.h"
#include "robot/nav/control_sequence.h"

namespace fedec::robot::nav {

// Writes p_collision[i * horizon + t] in [0, 1], the probability that candidates[i]
// collides at or before its step t, for all candidates of `horizon` controls of dt, seen
// from `start` (a model looks at the current image; `start` is for simulated or oracle
// scorers). p_collision.size() == candidates.size() * horizon.
using CollisionScorer =
    std::function<Status(const State& start, std::span<const ControlSequence> candidates,
                         std::span<double> p_collision)>;

// Which sequence a plan drives.
enum class SamplingDrive {
  kCheapest,  // The candidate of least J (ours).
  kMppiMean,  // MPPI's weighted mean of all candidates (BADGR's).
};

struct SamplingOptions {
  int horizon_steps = 8;  // BADGR's H.
  double dt_s = 0.25;     // BADGR's action step.
  ControlLimits limits;
  Traction traction;
  double collision_weight = 50.0;  // Of p_H (after the neighbourhood rule).
  double goal_weight = 1.0;        // Per metre of cost-to-go at the end of the sequence.
  double heading_weight = 1.0;     // For facing away from the way down the cost-to-go.
  double smoothness_weight = 0.05;
  std::vector<double> arc_fractions = {0.25, 0.5, 0.75, 1.0};
  int random_samples = 256;      // BADGR's reference MPPI draws 4096.
  double noise_v_m_per_s = 0.3;  // Std of eps.
  double noise_omega_rad_per_s = 0.8;
  double noise_beta = 0.6;   // BADGR's smoothing of the noise.
  double temperature = 1.0;  // Of the MPPI weights, in units of J.
  SamplingDrive drive = SamplingDrive::kCheapest;
  // J's collision term uses the largest p_H among a candidate and its this many nearest
  // candidates in action space (candidate_risk.h); 0: its own p_H.
  int risk_neighbours = 0;
  bool use_memory = true;
  double memory_p = 0.5;
  CollisionMemoryOptions memory;
  uint64_t seed = 1;
};

// The rules for a learnt, imperfect scorer (measured in docs/navigation.md, "BADGR
// models that drive"): a collision counts as a candidate's when its neighbours' p says so
// too (risk_neighbours 8), and the memory blocks a cell once 3 plans predicted a
// collision there at p >= 0.1 (prior-corrected p, badgr_scorer.h). The defaults above are
// the rules for a perfect scorer (the collision oracle), whose every mark is true.
SamplingOptions WithLearntScorerRules(SamplingOptions options);

struct SamplingPlan {
  Control first;
  ControlSequence controls;
  std::vector<State> trajectory;
  double score = 0;
  double p_collision = 0;  // Of the chosen sequence at its last step (the weighted mean
                           // of the candidates' for the MPPI mean).
  int chosen = -1;         // The candidate driven; -1 for the MPPI mean.
  int candidates = 0;
  int blocked_cells = 0;  // In the memory after this plan.
};

class SamplingPlanner {
 public:
  explicit SamplingPlanner(const SamplingOptions& options);

  // Fails with the scorer's error, or kInternal if it returns a probability off [0, 1].
  StatusOr<SamplingPlan> Plan(const State& start, const Control& current,
                              const Eigen::Vector2d& goal_m, const CollisionScorer& scorer);

  // Forgets the warm start and the memory (a new trial).
  void Reset() {
    mean_.reset();
    best_.reset();
    memory_.reset();
  }

 private:
  std::vector<ControlSequence> Candidates(const State& start, const Control& current,
                                          const Eigen::Vector2d& goal_m);
  ControlSequence Sampled(const ControlSequence& mean, const Control& current);
  // Marks where candidates would collide; REQUIRES: memory_ is set.
  void Remember(const std::vector<std::vector<State>>& rollouts, std::span<const double> p);
  // The plan driving candidates[best] (whose rollout is best_rollout) or the MPPI mean
  // (mean_, already updated), by options_.drive.
  SamplingPlan Chosen(const State& start, const std::vector<ControlSequence>& candidates,
                      std::vector<State> best_rollout, size_t best, const std::vector<double>& j,
                      const std::vector<double>& p_last, const std::vector<double>& weights) const;
  double Score(const ControlSequence& u, const std::vector<State>& states, double p_last,
               const Control& current, const Eigen::Vector2d& goal_m);

  SamplingOptions options_;
  std::mt19937_64 rng_;
  std::optional<ControlSequence> mean_;  // MPPI's.
  std::optional<ControlSequence> best_;  // The sequence chosen last.
  std::optional<CollisionMemory> memory_;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_SAMPLING_PLANNER_H_
