// TrajectoryCost: the MPC's objective over one horizon, with the gradient and the
// Gauss-Newton curvature the solver needs.
//
// For states s_1..s_N (position p_k) and controls u_0..u_{N-1} (v_k, omega_k):
//
//   F = sum_{k=1..N} w_goal_k h(p_k)                           goal distance
//     + sum_{k=1..N} w_trav (1 - mu_hat(p_k))                  traversability
//     + sum_{k=1..N} w_obs max(0, tau - mu_hat(p_k))^2 / tau^2 obstacles
//     + sum_{k=0..N-1} w_v v_k^2 + w_omega omega_k^2          control effort
//     + sum_{k=0..N-1} w_dv (v_k - v_{k-1})^2 + w_domega (...)^2   smoothness
//
// where u_{-1} is the control being applied now, w_goal_k = w_goal for k < N and
// w_goal + w_goal_terminal at k = N, and h(p) = sqrt(|p - g|^2 + c^2) - c is the
// distance to the goal g smoothed within c of it (so that the pull toward the goal does not
// grow with its distance, and the trade against traversability is the same 50 m or 5 m
// away from it). With a CostToGo, h is its value instead: the cost of the cheapest way to
// the goal over the whole map, so that detours longer than the horizon are downhill too.
// The obstacle term is zero above mu_hat = tau (0.15) and rises to w_obs (50) at 0: a wall
// the goal's pull cannot buy its way through, while slow ground (mu 0.2-0.3) costs only
// through the traversability term.
//
// Curvature: each non-quadratic term w f(p) >= 0 is written as a residual
// r = sqrt(w f(p) + eps), which keeps its gradient exact (d r^2 = w df) and gives the PSD
// Gauss-Newton block (w df)(w df)^T / (4 r^2); the quadratic control terms are exact.
//
// Thread-safety: immutable after construction; the map must outlive the cost.
#ifndef FEDEC_ROBOT_NAV_TRAJECTORY_COST_H_
#define FEDEC_ROBOT_NAV_TRAJECTORY_COST_H_

#include <vector>

#include "Eigen/Core"
#include "robot/nav/control_sequence.h"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {

struct CostWeights {
  double goal = 1.0;           // Per step, per metre of distance.
  double goal_terminal = 5.0;  // Extra on the last state.
  double goal_smoothing_m = 0.5;
  double traversability = 4.0;  // Per step, on (1 - mu_hat).
  double obstacle = 50.0;       // Per step, at mu_hat = 0.
  double obstacle_mu = 0.15;    // tau: where the obstacle term starts.
  double effort_v = 0.05;
  double effort_omega = 0.05;
  double smooth_v = 0.5;
  double smooth_omega = 0.5;
};

// The value of one state's terms and their derivatives in (x, y); heading does not enter.
struct StateTerm {
  double value = 0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  Eigen::Matrix2d gauss_newton = Eigen::Matrix2d::Zero();
};

class TrajectoryCost {
 public:
  // `map` may be null: no traversability term (open ground everywhere). `cost_to_go` may be
  // null: the straight-line goal distance. Both must outlive the cost.
  TrajectoryCost(const CostWeights& weights, Eigen::Vector2d goal_m, const TraversabilityMap* map,
                 int horizon_steps, const CostToGo* cost_to_go = nullptr);

  // The terms of state s_k, k in [1, N] (k == N adds the terminal weight).
  StateTerm StateTerms(int k, const State& s) const;

  // The control terms' value; with `gradient` (size 2N, order v_0, omega_0, v_1, ...) also
  // their gradient. The Hessian of these terms is constant: see ControlHessian.
  double ControlTerms(const ControlSequence& u, const Control& previous,
                      Eigen::VectorXd* gradient) const;
  // The exact Hessian of the control terms: entries (i, i) and (i, i + 2) of the 2N x 2N
  // matrix, i.e. the diagonal for index i and the coupling with the next step.
  double ControlHessianDiagonal(int i) const;
  double ControlHessianNext(int i) const;  // (i, i + 2); 0 past the end.

  // F for a rolled-out trajectory: states[k - 1] is s_k.
  double Total(const std::vector<State>& states, const ControlSequence& u,
               const Control& previous) const;

  const CostWeights& weights() const { return weights_; }
  const Eigen::Vector2d& goal() const { return goal_; }
  int horizon_steps() const { return horizon_steps_; }

 private:
  CostWeights weights_;
  Eigen::Vector2d goal_;
  const TraversabilityMap* map_;
  int horizon_steps_;
  const CostToGo* cost_to_go_;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_TRAJECTORY_COST_H_
