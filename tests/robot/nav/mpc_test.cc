// GCC 12 reports false "may be used uninitialized" warnings inside its own AVX-512
// intrinsics when Eigen's blocked GEMM (used by PartialPivLU) is inlined with -march=native
// (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "robot/nav/mpc.h"

#include <cmath>
#include <numbers>

#include "Eigen/LU"
#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

constexpr double kReachedM = 1.5;

struct Trial {
  bool reached = false;
  int steps = 0;
  double closest_to_obstacle_m = 1e9;
  std::vector<MpcPlan> plans;
};

// Closed loop with the planner's own model as the world: plan, apply the first control for
// one step, repeat.
Trial Drive(Mpc& mpc, State start, Eigen::Vector2d goal, const TraversabilityMap* map,
            Eigen::Vector2d obstacle = {1e9, 1e9}, int max_steps = 300) {
  Trial t;
  State s = start;
  Control current;
  for (; t.steps < max_steps; ++t.steps) {
    if ((Eigen::Vector2d(s.x_m, s.y_m) - goal).norm() < kReachedM) {
      t.reached = true;
      break;
    }
    StatusOr<MpcPlan> plan = mpc.Plan({s, current, goal, map});
    EXPECT_TRUE(plan.ok()) << plan.status();
    if (!plan.ok()) break;
    current = plan->first;
    s = Step(s, current, mpc.options().traction, mpc.options().dt_s);
    t.closest_to_obstacle_m =
        std::min(t.closest_to_obstacle_m, (Eigen::Vector2d(s.x_m, s.y_m) - obstacle).norm());
    t.plans.push_back(std::move(*plan));
  }
  return t;
}

// Open ground (mu = 1) with a disk of mu = 0 of radius 1 m at (5, 0), inflated by the
// robot's half-width as the planner would read it.
TraversabilityMap ObstacleOnTheLine() {
  GridSpec spec{.origin_x_m = -3, .origin_y_m = -6, .resolution_m = 0.1, .cols = 160, .rows = 120};
  TraversabilityMap map(spec, 1.0);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) map.SetCell(c, r, 1.0);
  }
  map.FillDisk(5, 0, 1.0, 0.0);
  return map.Inflated(0.3, 0.3);
}

TEST(Mpc, DrivesStraightToAGoalInTheOpen) {
  Mpc mpc(MpcOptions{});
  const Trial t = Drive(mpc, {0, 0, 0}, {10, 0}, nullptr);
  EXPECT_TRUE(t.reached);
  EXPECT_LT(t.steps, 110);  // 8.5 m at 1 m/s plus the ramp.
  for (const MpcPlan& p : t.plans) {
    for (const State& s : p.trajectory) EXPECT_LT(std::abs(s.y_m), 0.05);
  }
}

TEST(Mpc, TurnsAroundForAGoalBehind) {
  Mpc mpc(MpcOptions{});
  const Trial t = Drive(mpc, {0, 0, 0}, {-6, 1}, nullptr);
  EXPECT_TRUE(t.reached);
}

TEST(Mpc, DrivesAroundALowMuDiskOnTheLineWithoutEnteringIt) {
  const TraversabilityMap map = ObstacleOnTheLine();
  Mpc mpc(MpcOptions{});
  const Trial t = Drive(mpc, {0, 0, 0}, {10, 0}, &map, {5, 0});
  EXPECT_TRUE(t.reached);
  EXPECT_GT(t.closest_to_obstacle_m, 1.0);
}

TEST(Mpc, CostToGoLeadsAroundAWallWiderThanTheHorizon) {
  // A wall 8 m wide across the line at x = 5: the way round is 4 m to the side, beyond the
  // 2.5 m the MPC sees.
  GridSpec spec{.origin_x_m = -3, .origin_y_m = -8, .resolution_m = 0.1, .cols = 160, .rows = 160};
  TraversabilityMap raw(spec, 1.0);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      const Eigen::Vector2d p = raw.CellCenter(c, r);
      raw.SetCell(c, r, std::abs(p.x() - 5) < 0.2 && std::abs(p.y()) < 4 ? 0.0 : 1.0);
    }
  }
  const TraversabilityMap map = raw.Inflated(0.3, 0.3);
  const CostToGo guide(raw, {10, 0}, CostToGoOptions{});
  Mpc mpc(MpcOptions{});
  State s{0, 0.3, 0};
  Control current;
  bool reached = false;
  double lowest_mu = 1;
  for (int step = 0; step < 400 && !reached; ++step) {
    StatusOr<MpcPlan> plan = mpc.Plan({s, current, {10, 0}, &map, &guide});
    ASSERT_TRUE(plan.ok());
    current = plan->first;
    s = Step(s, current, mpc.options().traction, mpc.options().dt_s);
    lowest_mu = std::min(lowest_mu, raw.Sample(s.x_m, s.y_m).mu);
    reached = (Eigen::Vector2d(s.x_m, s.y_m) - Eigen::Vector2d(10, 0)).norm() < kReachedM;
  }
  EXPECT_TRUE(reached);
  EXPECT_EQ(lowest_mu, 1.0);  // Never on the wall.
}

TEST(Mpc, SparseKktSolveMatchesADenseSolveOfTheSameSystem) {
  const TraversabilityMap map = ObstacleOnTheLine();
  Mpc mpc(MpcOptions{});
  ASSERT_TRUE(mpc.Plan({{2.5, 0.3, 0.1}, {0.8, 0.0}, {10, 0}, &map}).ok());
  const Eigen::MatrixXd dense = mpc.last_kkt().ToDense();
  ASSERT_EQ(dense.rows(), 8 * 25);
  const Eigen::VectorXd reference = dense.partialPivLu().solve(mpc.last_rhs());
  const double relative = (mpc.last_solution() - reference).norm() / reference.norm();
  EXPECT_LT(relative, 1e-8);
  EXPECT_EQ(mpc.last_kkt().analyze_count(), 1);  // Every iteration reused the analysis.
  EXPECT_GT(mpc.last_kkt().factorize_count(), 1);
}

TEST(Mpc, CholmodAndDenseSolversGiveTheSamePlan) {
  const TraversabilityMap map = ObstacleOnTheLine();
  MpcOptions dense_options;
  dense_options.solver = KktSolver::kDenseLu;
  Mpc sparse(MpcOptions{}), dense(dense_options);
  const MpcRequest request{{2.5, 0.3, 0.1}, {0.8, 0.0}, {10, 0}, &map};
  StatusOr<MpcPlan> a = sparse.Plan(request), b = dense.Plan(request);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(a->first.v_m_per_s, b->first.v_m_per_s, 1e-6);
  EXPECT_NEAR(a->first.omega_rad_per_s, b->first.omega_rad_per_s, 1e-6);
  EXPECT_EQ(a->stats.iterations, b->stats.iterations);
}

TEST(Mpc, AdjointGradientMatchesFiniteDifferencesOfTheCost) {
  const TraversabilityMap map = ObstacleOnTheLine();
  Mpc mpc(MpcOptions{});
  const MpcRequest request{{2.6, 0.4, 0.2}, {0.5, 0.1}, {10, 0}, &map};
  ControlSequence u(25);
  for (int k = 0; k < 25; ++k) u[k] = {0.6 + 0.01 * k, 0.3 * std::sin(0.3 * k)};
  const Eigen::VectorXd g = mpc.CostGradient(request, u);
  for (int i = 0; i < 50; ++i) {
    ControlSequence plus = u, minus = u;
    const double h = 1e-6;
    (i % 2 == 0 ? plus[i / 2].v_m_per_s : plus[i / 2].omega_rad_per_s) += h;
    (i % 2 == 0 ? minus[i / 2].v_m_per_s : minus[i / 2].omega_rad_per_s) -= h;
    const double fd = (mpc.Cost(request, plus) - mpc.Cost(request, minus)) / (2 * h);
    EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "component " << i;
  }
}

TEST(Mpc, EveryPlannedControlRespectsTheBox) {
  MpcOptions options;
  options.limits = {0.7, 0.6};
  Mpc mpc(options);
  const Trial t = Drive(mpc, {0, 0, 0}, {-5, -3}, nullptr);  // Needs a hard turn.
  EXPECT_TRUE(t.reached);
  int at_bound = 0;
  for (const MpcPlan& p : t.plans) {
    at_bound += p.stats.active_bounds;
    for (const Control& u : p.controls) {
      EXPECT_GE(u.v_m_per_s, 0.0);
      EXPECT_LE(u.v_m_per_s, 0.7);
      EXPECT_LE(std::abs(u.omega_rad_per_s), 0.6);
    }
  }
  EXPECT_GT(at_bound, 0);  // The turn saturates omega: the active set was exercised.
}

TEST(Mpc, WarmStartTakesFewerIterationsThanColdStarts) {
  const TraversabilityMap map = ObstacleOnTheLine();
  MpcOptions options;
  options.sampled_starts_refined = 0;  // Warm start only (one guess when cold).
  Mpc warm(options), cold(options);
  State s{0, 0.2, 0};
  Control current;
  int warm_iterations = 0, cold_iterations = 0;
  for (int step = 0; step < 30; ++step) {
    const MpcRequest request{s, current, {10, 0}, &map};
    StatusOr<MpcPlan> w = warm.Plan(request);
    cold.Reset();
    StatusOr<MpcPlan> c = cold.Plan(request);
    ASSERT_TRUE(w.ok() && c.ok());
    if (step > 0) {
      EXPECT_TRUE(w->stats.warm_started);
      warm_iterations += w->stats.iterations;
      cold_iterations += c->stats.iterations;
    }
    current = w->first;
    s = Step(s, current, options.traction, options.dt_s);
  }
  EXPECT_LT(warm_iterations, cold_iterations);
}

}  // namespace
}  // namespace fedec::robot::nav
