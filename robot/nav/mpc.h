// Mpc: the nonlinear model-predictive controller that drives the robot to a goal over the
// traversability map (the planner of the paper's navigation experiments).
//
// Problem. Over N steps of dt (25 x 0.1 s = 2.5 s by default) choose controls u_0..u_{N-1}
// in the box v in [0, v_max], omega in [-omega_max, omega_max] minimising TrajectoryCost
// (goal distance, control effort, smoothness, w (1 - mu_hat) along the path), subject to the
// mu/nu kinodynamics of kinodynamics.h from the current state.
//
// Method: Gauss-Newton SQP in multiple-shooting form with feasible iterates.
// - Unknowns, stacked per step k: (u_k, s_{k+1}, lambda_{k+1}), 8 N of them; the
//   dynamics, linearised along the current rollout, are equality constraints
//   ds_{k+1} = A_k ds_k + B_k du_k. The Gauss-Newton (+ Levenberg damping) Hessian is block
//   banded and the KKT matrix [H C'; C -delta I] is symmetric quasi-definite, so it has an
//   LDL' factorisation without pivoting; in this stage-wise order it is banded (half-band
//   12) and eliminating each stage's controls and states before its multipliers keeps that
//   factorisation stable. CHOLMOD analyses it once (the pattern never changes) and refactors
//   only numerically at every iteration of every solve.
// - Iterates stay dynamically feasible: each step updates the controls and the states are
//   rolled out again with the nonlinear model. With feasible iterates the KKT step equals the
//   condensed Gauss-Newton step in u, computed in O(N) instead of O(N^3).
// - Box constraints by a projected Newton active set (Bertsekas): a control at a bound whose
//   reduced gradient pushes outward is held fixed for the step (its row and column become the
//   identity, same pattern); the others take the KKT step, and a backtracking Armijo search
//   runs along the projection of the step onto the box. Every iterate is inside the box.
// - Warm start by shifting the previous plan one step, plus sampled initial guesses
//   (straight, arcs left and right, a turn toward the goal): the warm start and the
//   best-scoring guesses are refined and the cheapest result wins, which lets the robot
//   switch sides around an obstacle that the local gradient alone would not.
//
// Thread-safety: not thread-safe; one Mpc per control loop.
#ifndef FEDEC_ROBOT_NAV_MPC_H_
#define FEDEC_ROBOT_NAV_MPC_H_

#include <optional>
#include <vector>

#include "Eigen/Core"
#include "common/base/statusor.h"
#include "robot/nav/control_sequence.h"
#include "robot/nav/sparse_ldlt.h"
#include "robot/nav/trajectory_cost.h"

namespace fedec::robot::nav {

enum class KktSolver {
  kCholmod,  // Sparse LDL' (the planner's solver).
  kDenseLu,  // Eigen dense partial-pivot LU of the same matrix: the reference and the peer.
};

struct MpcOptions {
  int horizon_steps = 25;
  double dt_s = 0.1;
  ControlLimits limits;
  CostWeights weights;
  Traction traction;  // The traction the prediction assumes (from state estimation).
  int max_iterations = 30;
  double relative_tolerance = 1e-6;  // Stop when a step lowers F by less than this x F.
  double gradient_tolerance = 1e-6;  // Stop when the projected gradient is this small.
  double damping = 1e-4;             // Levenberg damping added to the Hessian diagonal.
  std::vector<double> arc_fractions = {0.35, 1.0};
  int sampled_starts_refined = 2;  // Besides the warm start (at least 1 without it).
  KktSolver solver = KktSolver::kCholmod;
};

struct SolveStats {
  int iterations = 0;          // Gauss-Newton iterations over every refined start.
  int iterations_of_best = 0;  // Those of the start that won.
  int starts_refined = 0;
  bool warm_started = false;  // A shifted previous plan was among the starts.
  bool best_was_warm = false;
  bool converged = false;   // The winning start met a tolerance before max_iterations.
  double initial_cost = 0;  // Of the winning start.
  double final_cost = 0;
  int active_bounds = 0;  // Controls at a bound in the final plan.
};

struct MpcRequest {
  State start;
  Control current;         // The control being applied now (u_{-1} of the smoothness term).
  Eigen::Vector2d goal_m;  // In the local ENU frame.
  const TraversabilityMap* map = nullptr;  // Null: no traversability term.
  const CostToGo* cost_to_go = nullptr;    // Null: the straight-line goal distance.
};

struct MpcPlan {
  Control first;                  // Apply this now.
  ControlSequence controls;       // All N.
  std::vector<State> trajectory;  // s_1..s_N predicted.
  SolveStats stats;
};

class Mpc {
 public:
  explicit Mpc(const MpcOptions& options);

  // One MPC step. Fails only if the linear algebra does (a non-finite map or state).
  StatusOr<MpcPlan> Plan(const MpcRequest& request);

  // F of a control sequence from request.start, and its gradient with respect to the
  // stacked controls (v_0, omega_0, v_1, ...) through the dynamics (an adjoint sweep).
  double Cost(const MpcRequest& request, const ControlSequence& u) const;
  Eigen::VectorXd CostGradient(const MpcRequest& request, const ControlSequence& u) const;

  // Forgets the previous plan: the next Plan starts cold.
  void Reset() { previous_.reset(); }

  const MpcOptions& options() const { return options_; }
  // The last KKT system solved, its right-hand side and solution (for tests).
  const SparseLdlt& last_kkt() const { return kkt_; }
  const Eigen::VectorXd& last_rhs() const { return rhs_; }
  const Eigen::VectorXd& last_solution() const { return solution_; }

 private:
  struct Linearization;
  struct Refined {
    ControlSequence controls;
    std::vector<State> states;
    double initial_cost = 0;
    double cost = 0;
    int iterations = 0;
    bool converged = false;
  };

  StatusOr<Refined> Refine(const MpcRequest& request, const TrajectoryCost& cost,
                           ControlSequence initial);
  void Linearize(const MpcRequest& request, const TrajectoryCost& cost, const ControlSequence& u,
                 const std::vector<State>& states, Linearization* lin) const;
  // Marks the controls held at a bound (at it, gradient pointing out); returns the
  // infinity norm of the projected gradient step, the first-order optimality measure.
  double ActiveSet(const ControlSequence& u, const Eigen::VectorXd& gradient,
                   std::vector<bool>* active) const;
  // Backtracking Armijo search along the projection of the KKT step onto the box. On
  // success updates *r and returns the decrease of F; nullopt when no step down to 1/64 of
  // it decreases F enough.
  std::optional<double> ProjectedLineSearch(const MpcRequest& request, const TrajectoryCost& cost,
                                            const Linearization& lin, Refined* r) const;
  void AssembleKkt(const TrajectoryCost& cost, const Linearization& lin,
                   const std::vector<bool>& active, double damping);
  Status SolveKkt();
  // The warm start (if any) and the best-scoring initial guesses, in that order.
  std::vector<ControlSequence> Starts(const MpcRequest& request, const TrajectoryCost& cost) const;
  std::vector<ControlSequence> InitialGuesses(const MpcRequest& request,
                                              const TrajectoryCost& cost) const;

  MpcOptions options_;
  SparseLdlt kkt_;
  Eigen::VectorXd rhs_;
  Eigen::VectorXd solution_;
  std::optional<ControlSequence> previous_;
};

// The KKT layout (exposed for tests): the index of u_k's component j, and of s_{k+1}'s and
// lambda_{k+1}'s component i.
int KktControlIndex(int k, int j);
int KktMultiplierIndex(int k, int i);
int KktStateIndex(int k, int i);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_MPC_H_
