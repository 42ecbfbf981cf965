#include "robot/nav/trajectory_cost.h"

#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {
namespace {

// Keeps the Gauss-Newton block of a term finite where the term vanishes, in units of
// the term's own weight.
constexpr double kResidualFloor = 0.01;

// Adds w f(p) with gradient w df: value, exact gradient, GN block.
void AddTerm(double w, double f, const Eigen::Vector2d& df, StateTerm* out) {
  if (w <= 0) return;
  const double r2 = w * f + kResidualFloor * w;
  out->value += w * f;
  out->gradient += w * df;
  out->gauss_newton += (w * df) * (w * df).transpose() / (4 * r2);
}

}  // namespace

TrajectoryCost::TrajectoryCost(const CostWeights& weights, Eigen::Vector2d goal_m,
                               const TraversabilityMap* map, int horizon_steps,
                               const CostToGo* cost_to_go)
    : weights_(weights),
      goal_(goal_m),
      map_(map),
      horizon_steps_(horizon_steps),
      cost_to_go_(cost_to_go) {
  CHECK_GT(horizon_steps, 0);
  CHECK_GT(weights.goal_smoothing_m, 0.0);
}

StateTerm TrajectoryCost::StateTerms(int k, const State& s) const {
  DCHECK(k >= 1 && k <= horizon_steps_);
  StateTerm term;
  const double w_goal = weights_.goal + (k == horizon_steps_ ? weights_.goal_terminal : 0.0);
  if (cost_to_go_ != nullptr) {
    const FieldSample f = cost_to_go_->Sample(s.x_m, s.y_m);
    AddTerm(w_goal, f.value, f.gradient, &term);
  } else {
    const Eigen::Vector2d d = Eigen::Vector2d(s.x_m, s.y_m) - goal_;
    const double c = weights_.goal_smoothing_m;
    const double root = std::sqrt(d.squaredNorm() + c * c);
    AddTerm(w_goal, root - c, d / root, &term);
  }
  if (map_ != nullptr) {
    const MuSample m = map_->Sample(s.x_m, s.y_m);
    AddTerm(weights_.traversability, 1.0 - m.mu, -m.gradient_per_m, &term);
    const double tau = weights_.obstacle_mu, below = tau - m.mu;
    if (below > 0) {
      AddTerm(weights_.obstacle, below * below / (tau * tau),
              -2 * below / (tau * tau) * m.gradient_per_m, &term);
    }
  }
  return term;
}

double TrajectoryCost::ControlTerms(const ControlSequence& u, const Control& previous,
                                    Eigen::VectorXd* gradient) const {
  CHECK_EQ(static_cast<int>(u.size()), horizon_steps_);
  if (gradient != nullptr) gradient->setZero(2 * horizon_steps_);
  double value = 0;
  const double effort[2] = {weights_.effort_v, weights_.effort_omega};
  const double smooth[2] = {weights_.smooth_v, weights_.smooth_omega};
  for (int k = 0; k < horizon_steps_; ++k) {
    const Control& before = k == 0 ? previous : u[k - 1];
    const double now[2] = {u[k].v_m_per_s, u[k].omega_rad_per_s};
    const double prev[2] = {before.v_m_per_s, before.omega_rad_per_s};
    for (int j = 0; j < 2; ++j) {
      const double delta = now[j] - prev[j];
      value += effort[j] * now[j] * now[j] + smooth[j] * delta * delta;
      if (gradient == nullptr) continue;
      (*gradient)[2 * k + j] += 2 * effort[j] * now[j] + 2 * smooth[j] * delta;
      if (k > 0) (*gradient)[2 * (k - 1) + j] -= 2 * smooth[j] * delta;
    }
  }
  return value;
}

double TrajectoryCost::ControlHessianDiagonal(int i) const {
  const int j = i % 2;
  const int k = i / 2;
  const double effort = j == 0 ? weights_.effort_v : weights_.effort_omega;
  const double smooth = j == 0 ? weights_.smooth_v : weights_.smooth_omega;
  // u_k appears in its own smoothness term and, before the last step, in the next one's.
  return 2 * effort + 2 * smooth * (k + 1 < horizon_steps_ ? 2 : 1);
}

double TrajectoryCost::ControlHessianNext(int i) const {
  if (i / 2 + 1 >= horizon_steps_) return 0;
  return -2 * (i % 2 == 0 ? weights_.smooth_v : weights_.smooth_omega);
}

double TrajectoryCost::Total(const std::vector<State>& states, const ControlSequence& u,
                             const Control& previous) const {
  CHECK_EQ(static_cast<int>(states.size()), horizon_steps_);
  double total = ControlTerms(u, previous, nullptr);
  for (int k = 1; k <= horizon_steps_; ++k) total += StateTerms(k, states[k - 1]).value;
  return total;
}

}  // namespace fedec::robot::nav
