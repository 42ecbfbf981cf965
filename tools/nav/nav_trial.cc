#include "tools/nav/nav_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>

#include "common/base/check.h"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/ground_projection.h"
#include "robot/nav/traversability_map.h"
#include "tools/nav/oracle_traversability.h"
#include "tools/sim/rng.h"

namespace fedec::nav {
namespace {

using Clock = std::chrono::steady_clock;

robot::nav::State ToState(const sim::Pose2D& p) { return {p.x, p.y, p.yaw}; }

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

robot::nav::TraversabilityMap WorldGrid(const sim::World& world, double resolution_m) {
  const int cells = static_cast<int>(std::ceil(2 * world.half_size_m() / resolution_m));
  return robot::nav::TraversabilityMap(
      {-world.half_size_m(), -world.half_size_m(), resolution_m, cells, cells});
}

// What both loops share: the goal, the time limit, driving the sim robot and the outcome.
class TrialLoop {
 public:
  TrialLoop(const sim::World& world, const TrialSpec& spec, const NavTrialOptions& options,
            double dt_s)
      : world_(world), options_(options), dt_s_(dt_s), robot_{spec.start} {
    substeps_ = static_cast<int>(std::lround(dt_s / options.robot.dt_s));
    CHECK_GE(substeps_, 1);
    max_steps_ = static_cast<int>(spec.timeout_s / dt_s);
  }

  // False once the trial has ended (reached or out of time), with the outcome set.
  bool Continue() {
    const sim::Pose2D& p = robot_.pose;
    if ((Eigen::Vector2d(p.x, p.y) - result.goal_m).norm() < options_.reached_m) {
      result.outcome = TrialOutcome::kReached;
      return false;
    }
    return result.steps < max_steps_;
  }

  // Applies `u` for one planning step; false on a collision (the outcome set).
  bool Drive(const robot::nav::Control& u) {
    return DriveSubsteps([&u](int) { return u; });
  }

  // One planning step, the control of each of its sim substeps from `u(substep)`.
  bool DriveSubsteps(const std::function<robot::nav::Control(int)>& u) {
    const sim::Pose2D before = robot_.pose;
    for (int i = 0; i < substeps_ && !robot_.collided; ++i) {
      const robot::nav::Control c = u(i);
      robot_ = sim::StepRobot(world_, options_.robot, robot_, static_cast<float>(c.v_m_per_s),
                              static_cast<float>(c.omega_rad_per_s));
    }
    ++result.steps;
    result.time_s += dt_s_;
    result.path_m += std::hypot(robot_.pose.x - before.x, robot_.pose.y - before.y);
    result.path.push_back(robot_.pose);
    if (robot_.collided) {
      result.outcome = TrialOutcome::kCollision;
      result.collided_obstacle = robot_.obstacle;
    }
    return !robot_.collided;
  }

  bool PredictNow() const { return result.steps % options_.predict_every_steps == 0; }
  double sim_dt_s() const { return options_.robot.dt_s; }
  int substeps() const { return substeps_; }
  const sim::Pose2D& pose() const { return robot_.pose; }
  robot::nav::State state() const { return ToState(robot_.pose); }

  TrialResult result;

 private:
  const sim::World& world_;
  const NavTrialOptions& options_;
  double dt_s_;
  int substeps_ = 1;
  int max_steps_ = 0;
  sim::RobotState robot_;
};

}  // namespace

const char* TrialOutcomeName(TrialOutcome outcome) {
  switch (outcome) {
    case TrialOutcome::kReached:
      return "reached";
    case TrialOutcome::kCollision:
      return "collision";
    case TrialOutcome::kTimeout:
      return "timeout";
  }
  return "?";
}

namespace {

// While the robot is stalled or recovering: the recovery's control for this step, or
// nullopt when the MPC plans it. Resets the MPC when a recovery starts.
std::optional<robot::nav::Control> RecoveryControl(
    const NavTrialOptions& options, const robot::nav::State& s, const Eigen::Vector2d& goal_m,
    const robot::nav::TraversabilityMap& map, const robot::nav::CostToGo& guide,
    robot::nav::StallRecovery& recovery, robot::nav::Mpc& mpc) {
  if (!recovery.Stalled() && !recovery.active()) return std::nullopt;
  // The raw map's clearance: the recovery must not touch what the robot has seen.
  const double clear_m = options.robot.radius_m + options.recovery.clearance_margin_m;
  if (!recovery.active() &&
      recovery.Start(s, goal_m, options.reached_m, map.Inflated(clear_m, 0))) {
    mpc.Reset();
  }
  const robot::nav::TraversabilityMap clearance =
      map.Crop(s.x_m, s.y_m, options.recovery.window_half_m).Inflated(clear_m, 0);
  return recovery.Next(s, clearance, guide);
}

}  // namespace

StatusOr<TrialResult> RunTrial(const sim::World& world, const TrialSpec& spec,
                               const NavTrialOptions& options,
                               const TraversabilityPredictor& predict, uint64_t render_seed) {
  CHECK_GE(options.predict_every_steps, 1);
  TrialLoop loop(world, spec, options, options.mpc.dt_s);
  ASSIGN_OR_RETURN(robot::nav::LocalFrame frame, robot::nav::LocalFrame::Create(spec.datum));
  ASSIGN_OR_RETURN(loop.result.goal_m, frame.ToPlanar(spec.goal));
  robot::nav::TraversabilityMap map = WorldGrid(world, options.map_resolution_m);
  const sim::Camera camera(options.camera);
  const robot::nav::PinholeCamera pinhole = CameraOf(camera);
  const robot::nav::CameraMount mount = MountOf(options.camera);
  robot::nav::ProjectionOptions projection;
  projection.max_depth_m = options.camera.max_range_m;
  projection.max_point_height_m = options.robot.height_m + 0.05;  // What the body can touch.
  robot::nav::Mpc mpc(options.mpc);
  robot::nav::StallRecovery recovery(options.recovery, options.mpc.limits, options.mpc.dt_s);
  recovery.Observe(loop.state());
  sim::Rng rng(render_seed);
  robot::nav::Control current;
  std::optional<robot::nav::CostToGo> guide;
  std::optional<robot::nav::TraversabilityMap> view;  // Cut and inflated when the map changes.
  while (loop.Continue()) {
    const robot::nav::State s = loop.state();
    if (loop.PredictNow()) {
      const auto t0 = Clock::now();
      const sim::Frame f = sim::Render(world, camera, loop.pose(), rng);
      ASSIGN_OR_RETURN(std::vector<float> mu, predict(f));
      loop.result.predict_ms.push_back(MsSince(t0));
      robot::nav::ProjectToGround(mu, DepthMetres(f), pinhole, mount, s, projection, &map);
      view.emplace(map.Crop(s.x_m, s.y_m, options.window_half_m)
                       .Inflated(options.inflate_m, options.blur_m));
    }
    if (loop.result.steps % options.guide_every_steps == 0) {
      if (options.guide_clearance_m > 0) {
        guide.emplace(map.Inflated(options.guide_clearance_m, 0), loop.result.goal_m,
                      options.cost_to_go);
      } else {
        guide.emplace(map, loop.result.goal_m, options.cost_to_go);
      }
    }
    if (const std::optional<robot::nav::Control> u =
            RecoveryControl(options, s, loop.result.goal_m, map, *guide, recovery, mpc)) {
      current = *u;
      if (!loop.Drive(current)) break;
      recovery.Observe(loop.state());
      continue;
    }
    const auto t0 = Clock::now();
    ASSIGN_OR_RETURN(robot::nav::MpcPlan plan, mpc.Plan({s, current, loop.result.goal_m, &*view,
                                                         options.mpc_guide ? &*guide : nullptr}));
    loop.result.plan_ms.push_back(MsSince(t0));
    loop.result.plan_iterations.push_back(plan.stats.iterations);
    current = plan.first;
    if (!loop.Drive(current)) break;
    recovery.Observe(loop.state());
  }
  loop.result.recoveries = recovery.recoveries();
  return std::move(loop.result);
}

StatusOr<TrialResult> RunSamplingTrial(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options,
                                       const robot::nav::SamplingOptions& sampling,
                                       const FrameCollisionScorer& score, uint64_t render_seed) {
  CHECK_GE(options.predict_every_steps, 1);
  TrialLoop loop(world, spec, options, options.mpc.dt_s);
  ASSIGN_OR_RETURN(robot::nav::LocalFrame frame, robot::nav::LocalFrame::Create(spec.datum));
  ASSIGN_OR_RETURN(loop.result.goal_m, frame.ToPlanar(spec.goal));
  const sim::Camera camera(options.camera);
  robot::nav::SamplingPlanner planner(sampling);
  sim::Rng rng(render_seed);
  robot::nav::Control current;
  robot::nav::ControlSequence plan_controls;
  int since_plan = 0;  // Sim substeps driven since the plan.
  // The plan's control at a sim substep: its action steps are sampling.dt_s long, not
  // necessarily a multiple of the loop's step, so the switch can fall inside a step.
  const auto control_at = [&](int substep) {
    const double t_s = (since_plan + substep) * loop.sim_dt_s();
    const size_t k = static_cast<size_t>(std::floor(t_s / sampling.dt_s + 1e-9));
    return plan_controls[std::min(k, plan_controls.size() - 1)];
  };
  while (loop.Continue()) {
    const double plan_length_s = static_cast<double>(plan_controls.size()) * sampling.dt_s;
    if (loop.PredictNow() || since_plan * loop.sim_dt_s() >= plan_length_s - 1e-9) {
      const auto t0 = Clock::now();
      const sim::Frame f = sim::Render(world, camera, loop.pose(), rng);
      const robot::nav::CollisionScorer scorer =
          [&](const robot::nav::State& start,
              std::span<const robot::nav::ControlSequence> candidates,
              std::span<double> p) { return score(f, start, candidates, p); };
      ASSIGN_OR_RETURN(robot::nav::SamplingPlan plan,
                       planner.Plan(loop.state(), current, loop.result.goal_m, scorer));
      loop.result.plan_ms.push_back(MsSince(t0));
      loop.result.plan_iterations.push_back(plan.candidates);
      loop.result.driven.push_back({loop.state(), plan.controls, plan.p_collision});
      plan_controls = std::move(plan.controls);
      since_plan = 0;
    }
    const bool driving = loop.DriveSubsteps(control_at);
    since_plan += loop.substeps();
    current = control_at(0);
    if (!driving) break;
  }
  return std::move(loop.result);
}

}  // namespace fedec::nav
