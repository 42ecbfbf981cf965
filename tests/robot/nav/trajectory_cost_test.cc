#include "robot/nav/trajectory_cost.h"

#include <random>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TraversabilityMap Obstacle() {
  GridSpec spec{.origin_x_m = -2, .origin_y_m = -3, .resolution_m = 0.1, .cols = 80, .rows = 60};
  TraversabilityMap map(spec, 1.0);
  map.FillDisk(1.0, 0.0, 0.8, 0.0);
  return map.Inflated(0.0, 0.3);
}

TEST(TrajectoryCost, GoalTermIsSmoothedDistance) {
  CostWeights w;
  w.goal_terminal = 0;
  const TrajectoryCost cost(w, {3, 4}, nullptr, 5);
  const StateTerm far = cost.StateTerms(1, {0, 0, 0});
  EXPECT_NEAR(far.value, std::sqrt(25 + 0.25) - 0.5, 1e-12);
  EXPECT_NEAR(far.gradient.norm(), 5 / std::sqrt(25.25), 1e-12);
  EXPECT_NEAR(cost.StateTerms(1, {3, 4, 1}).value, 0.0, 1e-12);
  w.goal_terminal = 5;
  const TrajectoryCost terminal(w, {3, 4}, nullptr, 5);
  EXPECT_NEAR(terminal.StateTerms(5, {0, 0, 0}).value, 6 * far.value, 1e-12);
}

TEST(TrajectoryCost, StateGradientMatchesFiniteDifferencesAndGaussNewtonIsPsd) {
  const TraversabilityMap map = Obstacle();
  const TrajectoryCost cost(CostWeights{}, {4, 0.5}, &map, 10);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.5, 2.5), y(-1.2, 1.2);
  for (int i = 0; i < 50; ++i) {
    const State s{x(rng), y(rng), 0.3};
    const StateTerm t = cost.StateTerms(3, s);
    const double h = 1e-6;
    const double fx = (cost.StateTerms(3, {s.x_m + h, s.y_m, 0}).value -
                       cost.StateTerms(3, {s.x_m - h, s.y_m, 0}).value) /
                      (2 * h);
    const double fy = (cost.StateTerms(3, {s.x_m, s.y_m + h, 0}).value -
                       cost.StateTerms(3, {s.x_m, s.y_m - h, 0}).value) /
                      (2 * h);
    EXPECT_NEAR(t.gradient.x(), fx, 1e-5) << s.x_m << " " << s.y_m;
    EXPECT_NEAR(t.gradient.y(), fy, 1e-5) << s.x_m << " " << s.y_m;
    // A symmetric 2 x 2 matrix is PSD iff its diagonal and determinant are non-negative.
    // Exact on every CPU and build: entry (i, j) is (w df_i)(w df_j) / (4 r2) summed over
    // the same terms in the same order, and IEEE multiplication commutes; a division ends
    // each term, so no FMA can be contracted into one entry and not the other.
    EXPECT_EQ(t.gauss_newton(0, 1), t.gauss_newton(1, 0));
    EXPECT_GE(t.gauss_newton(0, 0), 0.0);
    const Eigen::Matrix2d& m = t.gauss_newton;
    EXPECT_GE(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0), -1e-9 * m.squaredNorm());
  }
}

TEST(TrajectoryCost, ControlGradientAndHessianMatchFiniteDifferences) {
  const int n = 6;
  const TrajectoryCost cost(CostWeights{}, {0, 0}, nullptr, n);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> d(-1, 1);
  ControlSequence u(n);
  for (Control& c : u) c = {d(rng), d(rng)};
  const Control previous{0.3, -0.2};
  Eigen::VectorXd g;
  cost.ControlTerms(u, previous, &g);
  for (int i = 0; i < 2 * n; ++i) {
    auto at = [&](double delta) {
      ControlSequence v = u;
      (i % 2 == 0 ? v[i / 2].v_m_per_s : v[i / 2].omega_rad_per_s) += delta;
      Eigen::VectorXd gv;
      const double f = cost.ControlTerms(v, previous, &gv);
      return std::make_pair(f, gv);
    };
    const double h = 1e-5;
    const auto [fp, gp] = at(h);
    const auto [fm, gm] = at(-h);
    EXPECT_NEAR(g[i], (fp - fm) / (2 * h), 1e-7) << i;
    const Eigen::VectorXd column = (gp - gm) / (2 * h);  // Exact: the terms are quadratic.
    EXPECT_NEAR(column[i], cost.ControlHessianDiagonal(i), 1e-6) << i;
    if (i + 2 < 2 * n) {
      EXPECT_NEAR(column[i + 2], cost.ControlHessianNext(i), 1e-6) << i;
    }
    if (i + 1 < 2 * n) {
      EXPECT_NEAR(column[i + 1], 0.0, 1e-6) << i;
    }
  }
}

}  // namespace
}  // namespace fedec::robot::nav
