// GCC 12 reports false "may be used uninitialized" warnings inside its own AVX-512
// intrinsics when Eigen's blocked GEMM (used by PartialPivLU) is inlined with -march=native
// (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "robot/nav/mpc.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "Eigen/LU"
#include "common/base/check.h"

namespace fedec::robot::nav {
namespace {

constexpr int kStride = 8;                     // (u_k: 2, s_{k+1}: 3, lambda_{k+1}: 3) per step.
constexpr double kDualRegularization = 1e-10;  // The -delta I block of the KKT matrix.
constexpr double kArmijo = 1e-4;
constexpr double kMinStep = 1.0 / 64;
constexpr double kMaxDamping = 1e4;

std::vector<std::pair<int, int>> KktPattern(int n_steps) {
  std::vector<std::pair<int, int>> e;
  for (int k = 0; k < n_steps; ++k) {
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        e.emplace_back(KktControlIndex(k, a), KktControlIndex(k, b));
        if (k + 1 < n_steps) e.emplace_back(KktControlIndex(k, a), KktControlIndex(k + 1, b));
      }
    }
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        e.emplace_back(KktStateIndex(k, i), KktStateIndex(k, j));
        if (k > 0) e.emplace_back(KktMultiplierIndex(k, i), KktStateIndex(k - 1, j));
      }
      e.emplace_back(KktMultiplierIndex(k, i), KktStateIndex(k, i));
      for (int j = 0; j < 2; ++j) e.emplace_back(KktMultiplierIndex(k, i), KktControlIndex(k, j));
    }
  }
  return e;
}

double Component(const Control& u, int j) { return j == 0 ? u.v_m_per_s : u.omega_rad_per_s; }

double& Component(Control& u, int j) { return j == 0 ? u.v_m_per_s : u.omega_rad_per_s; }

double Upper(const ControlLimits& l, int j) {
  return j == 0 ? l.v_max_m_per_s : l.omega_max_rad_per_s;
}

double Lower(const ControlLimits& l, int j) { return j == 0 ? 0.0 : -l.omega_max_rad_per_s; }

ControlSequence ClampAll(ControlSequence u, const ControlLimits& limits) {
  for (Control& c : u) c = Clamp(c, limits);
  return u;
}

}  // namespace

int KktControlIndex(int k, int j) { return kStride * k + j; }
int KktStateIndex(int k, int i) { return kStride * k + 2 + i; }
int KktMultiplierIndex(int k, int i) { return kStride * k + 5 + i; }

struct Mpc::Linearization {
  std::vector<StepJacobians> jacobians;  // Step k: (s_k, u_k) -> s_{k+1}.
  std::vector<StateTerm> terms;          // terms[k] for s_{k+1}.
  Eigen::VectorXd control_gradient;      // Partial dF/du of the control terms.
  Eigen::VectorXd reduced_gradient;      // dF/du through the dynamics.
};

Mpc::Mpc(const MpcOptions& options)
    : options_(options), kkt_(kStride * options.horizon_steps, KktPattern(options.horizon_steps)) {
  CHECK_GT(options.horizon_steps, 0);
  CHECK_GT(options.dt_s, 0.0);
  CHECK_GT(options.limits.v_max_m_per_s, 0.0);
  CHECK_GT(options.limits.omega_max_rad_per_s, 0.0);
  CHECK_GT(options.max_iterations, 0);
  rhs_.setZero(kkt_.size());
  solution_.setZero(kkt_.size());
}

void Mpc::Linearize(const MpcRequest& request, const TrajectoryCost& cost, const ControlSequence& u,
                    const std::vector<State>& states, Linearization* lin) const {
  const int n = options_.horizon_steps;
  lin->jacobians.resize(n);
  lin->terms.resize(n);
  State before = request.start;
  for (int k = 0; k < n; ++k) {
    StepWithJacobians(before, u[k], options_.traction, options_.dt_s, &lin->jacobians[k]);
    lin->terms[k] = cost.StateTerms(k + 1, states[k]);
    before = states[k];
  }
  cost.ControlTerms(u, request.current, &lin->control_gradient);
  // Adjoint sweep: p = dF/ds_{k+1} including everything downstream of it.
  lin->reduced_gradient = lin->control_gradient;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = n - 1; k >= 0; --k) {
    const Eigen::Vector3d own(lin->terms[k].gradient.x(), lin->terms[k].gradient.y(), 0);
    p = k + 1 < n ? Eigen::Vector3d(own + lin->jacobians[k + 1].wrt_state.transpose() * p) : own;
    lin->reduced_gradient.segment<2>(2 * k) += lin->jacobians[k].wrt_control.transpose() * p;
  }
}

void Mpc::AssembleKkt(const TrajectoryCost& cost, const Linearization& lin,
                      const std::vector<bool>& active, double damping) {
  kkt_.SetZero();
  rhs_.setZero(kkt_.size());
  for (int k = 0; k < options_.horizon_steps; ++k) {
    for (int j = 0; j < 2; ++j) {
      const int i = 2 * k + j, row = KktControlIndex(k, j);
      if (active[i]) {  // Held at its bound: du_i = 0, decoupled from everything.
        kkt_.Add(row, row, 1.0);
        continue;
      }
      kkt_.Add(row, row, cost.ControlHessianDiagonal(i) + damping);
      const double next = cost.ControlHessianNext(i);
      if (next != 0 && !active[i + 2]) kkt_.Add(row, KktControlIndex(k + 1, j), next);
      rhs_[row] = -lin.control_gradient[i];
    }
    const StateTerm& t = lin.terms[k];
    for (int a = 0; a < 3; ++a) {
      const int sa = KktStateIndex(k, a), ma = KktMultiplierIndex(k, a);
      kkt_.Add(sa, sa, damping);
      for (int b = a; b < 2 && a < 2; ++b) kkt_.Add(sa, KktStateIndex(k, b), t.gauss_newton(a, b));
      if (a < 2) rhs_[sa] = -t.gradient[a];
      // Constraint row: ds_{k+1} - A_k ds_k - B_k du_k = 0.
      kkt_.Add(ma, sa, 1.0);
      kkt_.Add(ma, ma, -kDualRegularization);
      for (int b = 0; b < 3 && k > 0; ++b) {
        kkt_.Add(ma, KktStateIndex(k - 1, b), -lin.jacobians[k].wrt_state(a, b));
      }
      for (int j = 0; j < 2; ++j) {
        if (!active[2 * k + j])
          kkt_.Add(ma, KktControlIndex(k, j), -lin.jacobians[k].wrt_control(a, j));
      }
    }
  }
}

Status Mpc::SolveKkt() {
  if (options_.solver == KktSolver::kDenseLu) {
    solution_ = kkt_.ToDense().partialPivLu().solve(rhs_);
    if (!solution_.allFinite()) return FailedPreconditionError("dense KKT solve: non-finite");
    return OkStatus();
  }
  RETURN_IF_ERROR(kkt_.Factorize());
  return kkt_.Solve(rhs_, &solution_);
}

double Mpc::ActiveSet(const ControlSequence& u, const Eigen::VectorXd& gradient,
                      std::vector<bool>* active) const {
  const ControlLimits& lim = options_.limits;
  double projected_gradient = 0;
  for (int i = 0; i < 2 * options_.horizon_steps; ++i) {
    const int j = i % 2;
    const double x = Component(u[i / 2], j), g = gradient[i];
    const double moved = std::clamp(x - g, Lower(lim, j), Upper(lim, j));
    projected_gradient = std::max(projected_gradient, std::abs(moved - x));
    (*active)[i] = (x <= Lower(lim, j) && g > 0) || (x >= Upper(lim, j) && g < 0);
  }
  return projected_gradient;
}

std::optional<double> Mpc::ProjectedLineSearch(const MpcRequest& request,
                                               const TrajectoryCost& cost, const Linearization& lin,
                                               Refined* r) const {
  const ControlLimits& lim = options_.limits;
  for (double alpha = 1.0; alpha >= kMinStep; alpha *= 0.5) {
    ControlSequence trial = r->controls;
    double slope = 0;  // Gradient times the projected step: negative for descent.
    for (int i = 0; i < 2 * options_.horizon_steps; ++i) {
      const int j = i % 2;
      double& u = Component(trial[i / 2], j);
      const double before = u;
      u = std::clamp(u + alpha * solution_[KktControlIndex(i / 2, j)], Lower(lim, j),
                     Upper(lim, j));
      slope += lin.reduced_gradient[i] * (u - before);
    }
    std::vector<State> states = Rollout(request.start, trial, options_.traction, options_.dt_s);
    const double f = cost.Total(states, trial, request.current);
    if (slope < 0 && f <= r->cost + kArmijo * slope) {
      const double decrease = r->cost - f;
      r->controls = std::move(trial);
      r->states = std::move(states);
      r->cost = f;
      return decrease;
    }
  }
  return std::nullopt;
}

StatusOr<Mpc::Refined> Mpc::Refine(const MpcRequest& request, const TrajectoryCost& cost,
                                   ControlSequence initial) {
  Refined r;
  r.controls = ClampAll(std::move(initial), options_.limits);
  r.states = Rollout(request.start, r.controls, options_.traction, options_.dt_s);
  r.cost = r.initial_cost = cost.Total(r.states, r.controls, request.current);
  double damping = options_.damping;
  Linearization lin;
  std::vector<bool> active(2 * options_.horizon_steps);
  while (r.iterations < options_.max_iterations) {
    Linearize(request, cost, r.controls, r.states, &lin);
    if (ActiveSet(r.controls, lin.reduced_gradient, &active) < options_.gradient_tolerance) {
      r.converged = true;
      break;
    }
    AssembleKkt(cost, lin, active, damping);
    RETURN_IF_ERROR(SolveKkt().WithContext("MPC step system"));
    ++r.iterations;
    const std::optional<double> decrease = ProjectedLineSearch(request, cost, lin, &r);
    if (!decrease) {
      damping *= 10;  // Levenberg: a shorter, more gradient-like step next time.
      if (damping > kMaxDamping) break;
      continue;
    }
    damping = std::max(options_.damping, damping * 0.1);
    if (*decrease <= options_.relative_tolerance * std::max(1.0, std::abs(r.cost))) {
      r.converged = true;
      break;
    }
  }
  return r;
}

std::vector<ControlSequence> Mpc::InitialGuesses(const MpcRequest& request,
                                                 const TrajectoryCost& cost) const {
  std::vector<ControlSequence> guesses =
      ArcCandidates(options_.horizon_steps, options_.limits, options_.arc_fractions);
  guesses.push_back(TowardGoal(request.start, cost.goal(), options_.horizon_steps, options_.limits,
                               options_.traction, options_.dt_s));
  if (request.cost_to_go != nullptr) {
    // Down the cost-to-go's steepest descent, re-aimed at every step.
    ControlSequence downhill(options_.horizon_steps);
    State s = request.start;
    for (Control& u : downhill) {
      const FieldSample f = request.cost_to_go->Sample(s.x_m, s.y_m);
      const double bearing = std::atan2(-f.gradient.y(), -f.gradient.x());
      u = Clamp({options_.limits.v_max_m_per_s, 2.0 * WrapAngle(bearing - s.heading_rad)},
                options_.limits);
      s = Step(s, u, options_.traction, options_.dt_s);
    }
    guesses.push_back(std::move(downhill));
  }
  return guesses;
}

Eigen::VectorXd Mpc::CostGradient(const MpcRequest& request, const ControlSequence& u) const {
  CHECK_EQ(static_cast<int>(u.size()), options_.horizon_steps);
  const TrajectoryCost cost(options_.weights, request.goal_m, request.map, options_.horizon_steps,
                            request.cost_to_go);
  Linearization lin;
  Linearize(request, cost, u, Rollout(request.start, u, options_.traction, options_.dt_s), &lin);
  return lin.reduced_gradient;
}

double Mpc::Cost(const MpcRequest& request, const ControlSequence& u) const {
  const TrajectoryCost cost(options_.weights, request.goal_m, request.map, options_.horizon_steps,
                            request.cost_to_go);
  return cost.Total(Rollout(request.start, u, options_.traction, options_.dt_s), u,
                    request.current);
}

std::vector<ControlSequence> Mpc::Starts(const MpcRequest& request,
                                         const TrajectoryCost& cost) const {
  std::vector<ControlSequence> starts;
  const bool warm = previous_.has_value();
  if (warm) starts.push_back(ShiftedByOneStep(*previous_));
  std::vector<ControlSequence> guesses = InitialGuesses(request, cost);
  std::vector<double> guess_cost;
  for (const ControlSequence& g : guesses) {
    guess_cost.push_back(cost.Total(Rollout(request.start, g, options_.traction, options_.dt_s), g,
                                    request.current));
  }
  std::vector<int> order(guesses.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return guess_cost[a] < guess_cost[b]; });
  const int sampled = std::max(options_.sampled_starts_refined, warm ? 0 : 1);
  for (int i = 0; i < sampled && i < static_cast<int>(order.size()); ++i) {
    starts.push_back(std::move(guesses[order[i]]));
  }
  return starts;
}

StatusOr<MpcPlan> Mpc::Plan(const MpcRequest& request) {
  const TrajectoryCost cost(options_.weights, request.goal_m, request.map, options_.horizon_steps,
                            request.cost_to_go);
  const bool warm = previous_.has_value();
  std::vector<ControlSequence> starts = Starts(request, cost);
  MpcPlan plan;
  std::optional<Refined> best;
  for (size_t i = 0; i < starts.size(); ++i) {
    StatusOr<Refined> r = Refine(request, cost, std::move(starts[i]));
    if (!r.ok()) return r.status();
    plan.stats.iterations += r->iterations;
    if (!best || r->cost < best->cost) {
      plan.stats.best_was_warm = warm && i == 0;
      best = std::move(*r);
    }
  }
  plan.stats.starts_refined = static_cast<int>(starts.size());
  plan.stats.warm_started = warm;
  plan.stats.iterations_of_best = best->iterations;
  plan.stats.converged = best->converged;
  plan.stats.initial_cost = best->initial_cost;
  plan.stats.final_cost = best->cost;
  for (const Control& u : best->controls) {
    for (int j = 0; j < 2; ++j) {
      const double x = Component(u, j);
      plan.stats.active_bounds += x <= Lower(options_.limits, j) || x >= Upper(options_.limits, j);
    }
  }
  previous_ = best->controls;
  plan.first = best->controls.front();
  plan.controls = std::move(best->controls);
  plan.trajectory = std::move(best->states);
  return plan;
}

}  // namespace fedec::robot::nav
