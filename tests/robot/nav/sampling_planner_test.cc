#include "robot/nav/sampling_planner.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

// An oracle in place of BADGR: p[i * H + t] = 1 from the first step t whose state is
// `hits(state)`.
template <typename Hits>
CollisionScorer OracleOf(Hits hits, const SamplingOptions& o) {
  return [hits, o](const State& start, std::span<const ControlSequence> candidates,
                   std::span<double> p) {
    const size_t h = static_cast<size_t>(o.horizon_steps);
    for (size_t i = 0; i < candidates.size(); ++i) {
      const std::vector<State> states = Rollout(start, candidates[i], o.traction, o.dt_s);
      bool hit = false;
      for (size_t t = 0; t < h; ++t) {
        hit = hit || hits(states[t]);
        p[i * h + t] = hit ? 1 : 0;
      }
    }
    return OkStatus();
  };
}

CollisionScorer PostAt(Eigen::Vector2d post, const SamplingOptions& o) {
  return OracleOf(
      [post](const State& s) { return (Eigen::Vector2d(s.x_m, s.y_m) - post).norm() < 1.3; }, o);
}

CollisionScorer NothingCollides(const SamplingOptions& o) {
  return OracleOf([](const State&) { return false; }, o);
}

struct Drive {
  bool reached = false;
  double closest_m = 1e9;  // To `obstacle`.
  double time_s = 0;
};

// Closed loop with the planner's own model as the world: plan, apply the first action
// step, until within 1.5 m of the goal or out of steps.
template <typename Distance>
Drive DriveTo(SamplingPlanner& planner, const SamplingOptions& o, const Eigen::Vector2d& goal,
              const CollisionScorer& scorer, Distance distance_to_obstacle, int max_steps) {
  State s{0, 0, 0};
  Control current;
  Drive d;
  for (int step = 0; step < max_steps && !d.reached; ++step) {
    StatusOr<SamplingPlan> plan = planner.Plan(s, current, goal, scorer);
    EXPECT_TRUE(plan.ok()) << plan.status();
    if (!plan.ok()) return d;
    current = plan->first;
    s = Step(s, current, o.traction, o.dt_s);
    d.time_s += o.dt_s;
    d.closest_m = std::min(d.closest_m, distance_to_obstacle(s));
    d.reached = (Eigen::Vector2d(s.x_m, s.y_m) - goal).norm() < 1.5;
  }
  return d;
}

TEST(SamplingPlanner, ReachesAGoalInTheOpenAboutAsFastAsTheStraightLine) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  const Drive d = DriveTo(
      planner, options, {10, 0}, NothingCollides(options), [](const State&) { return 1e9; }, 200);
  EXPECT_TRUE(d.reached);
  EXPECT_LT(d.time_s, 10.0);  // 8.5 m at 1 m/s, plus slack for the sampling.
}

TEST(SamplingPlanner, AvoidsWhatTheScorerFlagsAndReachesTheGoal) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  const Eigen::Vector2d post(5, 0);
  const Drive d = DriveTo(
      planner, options, {10, 0}, PostAt(post, options),
      [&](const State& s) { return (Eigen::Vector2d(s.x_m, s.y_m) - post).norm(); }, 200);
  EXPECT_TRUE(d.reached);
  EXPECT_GT(d.closest_m, 1.3);
}

// A wall across the way, from y = -6 to 6 at x = 3 (the robot's centre within 0.3 m of it
// collides), the goal behind it: 12 m wide, far more than 2 s of driving can get round.
double DistanceToWall(const State& s) {
  const double dy = std::max(0.0, std::fabs(s.y_m) - 6);
  return std::hypot(std::fabs(s.x_m - 3), dy);
}

bool HitsWall(const State& s) { return DistanceToWall(s) < 0.3; }

TEST(SamplingPlanner, GoesRoundAWallWiderThanItsHorizonWhenTheOracleSaysCollision) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  const Drive d =
      DriveTo(planner, options, {6, 0}, OracleOf(HitsWall, options), DistanceToWall, 400);
  EXPECT_TRUE(d.reached);
  EXPECT_GE(d.closest_m, 0.3);
}

TEST(SamplingPlanner, WithoutTheMemoryItStaysInFrontOfTheWideWall) {
  // What the memory is for: with the straight-line distance as the goal cost the same
  // wall is a minimum (the first version's 2/20 with the collision oracle).
  SamplingOptions options;
  options.use_memory = false;
  SamplingPlanner planner(options);
  const Drive d =
      DriveTo(planner, options, {6, 0}, OracleOf(HitsWall, options), DistanceToWall, 400);
  EXPECT_FALSE(d.reached);
  EXPECT_GE(d.closest_m, 0.3);
}

TEST(SamplingPlanner, RemembersWhereTheScorerSaidItWouldCollide) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {6, 0}, OracleOf(HitsWall, options));
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->blocked_cells, 0);  // The wall is 2.7 m away, beyond 2 s at full speed.
  plan = planner.Plan({1.5, 0, 0}, {}, {6, 0}, OracleOf(HitsWall, options));
  ASSERT_TRUE(plan.ok());
  EXPECT_GT(plan->blocked_cells, 0);
  EXPECT_EQ(plan->p_collision, 0.0);
}

TEST(SamplingPlanner, CloseInFrontOfAWallItStopsOrTurnsRatherThanCollide) {
  SamplingOptions options;
  options.random_samples = 0;
  SamplingPlanner planner(options);
  // A wall close ahead across the whole way, the goal behind it: every candidate that
  // moves forward more than 0.3 m collides (the tightest arc, half speed at full turn,
  // reaches 0.5 m).
  const CollisionScorer wall = OracleOf([](const State& s) { return s.x_m > 0.3; }, options);
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, wall);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->p_collision, 0.0);
  EXPECT_EQ(plan->first.v_m_per_s, 0.0);
}

TEST(SamplingPlanner, DrivingTheMppiMeanReachesAGoalInTheOpen) {
  SamplingOptions options;
  options.drive = SamplingDrive::kMppiMean;
  SamplingPlanner planner(options);
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, NothingCollides(options));
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->chosen, -1);  // Not one of the candidates.
  EXPECT_EQ(plan->trajectory.size(), plan->controls.size());
  SamplingPlanner again(options);
  const Drive d = DriveTo(
      again, options, {10, 0}, NothingCollides(options), [](const State&) { return 1e9; }, 200);
  EXPECT_TRUE(d.reached);
}

// A model that is right about everything nearly straight ahead colliding, but wrong about
// the one exactly straight candidate (p 0), the cheapest by its own p.
CollisionScorer MisjudgesStraightAhead(const SamplingOptions& o) {
  return [o](const State&, std::span<const ControlSequence> candidates, std::span<double> p) {
    const size_t h = static_cast<size_t>(o.horizon_steps);
    for (size_t i = 0; i < candidates.size(); ++i) {
      double omega = 0;
      bool straight = true;
      for (const Control& u : candidates[i]) {
        omega += u.omega_rad_per_s / static_cast<double>(h);
        straight = straight && u.omega_rad_per_s == 0 && u.v_m_per_s == o.limits.v_max_m_per_s;
      }
      const double q = !straight && std::fabs(omega) < 0.3 ? 1.0 : 0.0;
      for (size_t t = 0; t < h; ++t) p[i * h + t] = q;
    }
    return OkStatus();
  };
}

TEST(SamplingPlanner, NeighbourhoodRiskTurnsAwayFromAMisjudgedCandidate) {
  SamplingOptions options;
  options.use_memory = false;
  SamplingPlanner trusting(options);
  StatusOr<SamplingPlan> plan =
      trusting.Plan({0, 0, 0}, {}, {10, 0}, MisjudgesStraightAhead(options));
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->first.omega_rad_per_s, 0.0);  // It takes the misjudged one.
  options.risk_neighbours = 8;
  SamplingPlanner averse(options);
  plan = averse.Plan({0, 0, 0}, {}, {10, 0}, MisjudgesStraightAhead(options));
  ASSERT_TRUE(plan.ok());
  double omega = 0;
  for (const Control& u : plan->controls) omega += u.omega_rad_per_s / 8;
  EXPECT_GE(std::fabs(omega), 0.3);
}

TEST(SamplingPlanner, PlansBadgrsEightStepsOfAQuarterSecond) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, NothingCollides(options));
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->controls.size(), 8u);
  EXPECT_EQ(plan->trajectory.size(), 8u);
  EXPECT_GT(plan->candidates, options.random_samples);
}

TEST(SamplingPlanner, SameSeedSamePlan) {
  SamplingOptions options;
  SamplingPlanner a(options), b(options);
  const CollisionScorer scorer = PostAt({3, 0}, options);
  for (int i = 0; i < 3; ++i) {
    StatusOr<SamplingPlan> pa = a.Plan({0, 0, 0}, {}, {10, 0}, scorer);
    StatusOr<SamplingPlan> pb = b.Plan({0, 0, 0}, {}, {10, 0}, scorer);
    ASSERT_TRUE(pa.ok() && pb.ok());
    // Exact on every CPU: two planners with one seed run the same code on the same inputs.
    EXPECT_EQ(pa->first.omega_rad_per_s, pb->first.omega_rad_per_s);
  }
}

TEST(SamplingPlanner, RejectsProbabilitiesOffTheUnitInterval) {
  SamplingPlanner planner(SamplingOptions{});
  const CollisionScorer bad = [](const State&, std::span<const ControlSequence>,
                                 std::span<double> p) {
    for (double& x : p) x = 1.5;
    return OkStatus();
  };
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, bad);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kInternal);
  EXPECT_NE(plan.status().message().find("p = 1.5"), std::string_view::npos);
}

TEST(SamplingPlanner, PassesTheScorersErrorOnWithContext) {
  SamplingPlanner planner(SamplingOptions{});
  const CollisionScorer failing = [](const State&, std::span<const ControlSequence>,
                                     std::span<double>) {
    return UnavailableError("model not loaded");
  };
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, failing);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(plan.status().message().find("candidate action sequences"), std::string_view::npos);
}

}  // namespace
}  // namespace fedec::robot::nav
