// SamplingPlanner: the planner for action-conditioned models (BADGR), whose prediction is
// a collision probability per candidate action sequence rather than a map, so it has no
// gradient for Gauss-Newton to follow. Each step it samples candidate control sequences,
// has the model score them, and keeps the cheapest
//
//   score = TrajectoryCost without the map (goal distance, effort, smoothness)
//         + collision_weight * p_collision,
//
// as BADGR's own planner does (it uses MPPI; the argmin of a structured + random sample set
// is its zero-temperature limit). Candidates: straight and constant arcs at full and half
// speed, standing still and turning on the spot (without them a robot close in front of
// a wall has only colliding candidates: with a perfect collision oracle the first version
// collided in 16 of 20 parking trials), the turn toward the goal, the previous best shifted by one
// step, and `random_samples` smooth random perturbations of it (a seeded generator, so runs are
// reproducible).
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
#include "robot/nav/control_sequence.h"
#include "robot/nav/trajectory_cost.h"

namespace fedec::robot::nav {

// Writes p_collision[i] in [0, 1] for candidates[i], all of `horizon_steps` controls of dt,
// seen from `start` (the model looks at the current image; `start` is for simulated or
// oracle scorers). p_collision.size() == candidates.size().
using CollisionScorer =
    std::function<Status(const State& start, std::span<const ControlSequence> candidates,
                         std::span<double> p_collision)>;

struct SamplingOptions {
  int horizon_steps = 25;
  double dt_s = 0.1;
  ControlLimits limits;
  CostWeights weights;  // The traversability weight is not used.
  Traction traction;
  double collision_weight = 50.0;
  std::vector<double> arc_fractions = {0.25, 0.5, 0.75, 1.0};
  int random_samples = 64;
  double noise_v_m_per_s = 0.3;  // Std of the perturbations' knots.
  double noise_omega_rad_per_s = 0.6;
  int noise_knot_steps = 5;  // Perturbations are linear between knots this far apart.
  uint64_t seed = 1;
};

struct SamplingPlan {
  Control first;
  ControlSequence controls;
  std::vector<State> trajectory;
  double score = 0;
  double p_collision = 0;  // Of the chosen sequence.
  int candidates = 0;
};

class SamplingPlanner {
 public:
  explicit SamplingPlanner(const SamplingOptions& options);

  // Fails with the scorer's error, or kInternal if it returns a probability off [0, 1].
  StatusOr<SamplingPlan> Plan(const State& start, const Control& current,
                              const Eigen::Vector2d& goal_m, const CollisionScorer& scorer);

  void Reset() { previous_.reset(); }

 private:
  std::vector<ControlSequence> Candidates(const State& start, const Eigen::Vector2d& goal_m);
  ControlSequence Perturbed(const ControlSequence& base);

  SamplingOptions options_;
  std::mt19937_64 rng_;
  std::optional<ControlSequence> previous_;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_SAMPLING_PLANNER_H_
