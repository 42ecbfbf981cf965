#include "robot/nav/sampling_planner.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

// An oracle in place of BADGR: a sequence collides if its rollout comes within 1.3 m of
// a post at (5, 0).
CollisionScorer PostAt(Eigen::Vector2d post, const SamplingOptions& o) {
  return [post, o](const State& start, std::span<const ControlSequence> candidates,
                   std::span<double> p) {
    for (size_t i = 0; i < candidates.size(); ++i) {
      p[i] = 0;
      for (const State& s : Rollout(start, candidates[i], o.traction, o.dt_s)) {
        if ((Eigen::Vector2d(s.x_m, s.y_m) - post).norm() < 1.3) p[i] = 1;
      }
    }
    return OkStatus();
  };
}

TEST(SamplingPlanner, AvoidsWhatTheScorerFlagsAndReachesTheGoal) {
  SamplingOptions options;
  SamplingPlanner planner(options);
  const Eigen::Vector2d goal(10, 0), post(5, 0);
  const CollisionScorer scorer = PostAt(post, options);
  State s{0, 0, 0};
  Control current;
  bool reached = false;
  double closest = 1e9;
  for (int step = 0; step < 300 && !reached; ++step) {
    StatusOr<SamplingPlan> plan = planner.Plan(s, current, goal, scorer);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_GT(plan->candidates, 64);
    current = plan->first;
    s = Step(s, current, options.traction, options.dt_s);
    closest = std::min(closest, (Eigen::Vector2d(s.x_m, s.y_m) - post).norm());
    reached = (Eigen::Vector2d(s.x_m, s.y_m) - goal).norm() < 1.5;
  }
  EXPECT_TRUE(reached);
  EXPECT_GT(closest, 1.3);
}

TEST(SamplingPlanner, CloseInFrontOfAWallItStopsOrTurnsRatherThanCollide) {
  SamplingOptions options;
  options.random_samples = 0;
  SamplingPlanner planner(options);
  // A wall close ahead across the whole way, the goal behind it: every candidate that
  // moves forward more than 0.3 m collides (the tightest arc, half speed at full turn,
  // reaches 0.5 m).
  const CollisionScorer wall = [&](const State& start, std::span<const ControlSequence> c,
                                   std::span<double> p) {
    for (size_t i = 0; i < c.size(); ++i) {
      p[i] = 0;
      for (const State& s : Rollout(start, c[i], options.traction, options.dt_s)) {
        if (s.x_m > 0.3) p[i] = 1;
      }
    }
    return OkStatus();
  };
  StatusOr<SamplingPlan> plan = planner.Plan({0, 0, 0}, {}, {10, 0}, wall);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->p_collision, 0.0);
  EXPECT_EQ(plan->first.v_m_per_s, 0.0);
}

TEST(SamplingPlanner, SameSeedSamePlan) {
  SamplingOptions options;
  SamplingPlanner a(options), b(options);
  const CollisionScorer scorer = PostAt({3, 0}, options);
  for (int i = 0; i < 3; ++i) {
    StatusOr<SamplingPlan> pa = a.Plan({0, 0, 0}, {}, {10, 0}, scorer);
    StatusOr<SamplingPlan> pb = b.Plan({0, 0, 0}, {}, {10, 0}, scorer);
    ASSERT_TRUE(pa.ok() && pb.ok());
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
