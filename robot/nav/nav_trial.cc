#include "robot/nav/nav_trial.h"

#include <chrono>
#include <cmath>
#include <optional>

#include "common/base/check.h"
#include "common/sim/rng.h"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/ground_projection.h"
#include "robot/nav/oracle_traversability.h"
#include "robot/nav/traversability_map.h"

namespace fedec::robot::nav {
namespace {

State ToState(const sim::Pose2D& p) { return {p.x, p.y, p.yaw}; }

TraversabilityMap WorldGrid(const sim::World& world, double resolution_m) {
  const int cells = static_cast<int>(std::ceil(2 * world.half_size_m() / resolution_m));
  return TraversabilityMap(
      {-world.half_size_m(), -world.half_size_m(), resolution_m, cells, cells});
}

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

StatusOr<TrialResult> RunTrial(const sim::World& world, const TrialSpec& spec,
                               const NavTrialOptions& options,
                               const TraversabilityPredictor& predict, uint64_t render_seed) {
  const int substeps = static_cast<int>(std::lround(options.mpc.dt_s / options.robot.dt_s));
  CHECK_GE(substeps, 1);
  ASSIGN_OR_RETURN(LocalFrame frame, LocalFrame::Create(spec.datum));
  TrialResult result;
  ASSIGN_OR_RETURN(result.goal_m, frame.ToPlanar(spec.goal));
  TraversabilityMap map = WorldGrid(world, options.map_resolution_m);
  const sim::Camera camera(options.camera);
  const PinholeCamera pinhole = CameraOf(camera);
  const CameraMount mount = MountOf(options.camera);
  ProjectionOptions projection;
  projection.max_depth_m = options.camera.max_range_m;
  projection.max_point_height_m = options.robot.height_m + 0.05;  // What the body can touch.
  Mpc mpc(options.mpc);
  sim::Rng rng(render_seed);
  sim::RobotState robot{spec.start};
  Control current;
  const int max_steps = static_cast<int>(spec.timeout_s / options.mpc.dt_s);
  std::optional<CostToGo> guide;
  for (; result.steps < max_steps; ++result.steps) {
    const State s = ToState(robot.pose);
    if ((Eigen::Vector2d(s.x_m, s.y_m) - result.goal_m).norm() < options.reached_m) {
      result.outcome = TrialOutcome::kReached;
      return result;
    }
    const sim::Frame f = sim::Render(world, camera, robot.pose, rng);
    ASSIGN_OR_RETURN(std::vector<float> mu, predict(f));
    ProjectToGround(mu, DepthMetres(f), pinhole, mount, s, projection, &map);
    if (result.steps % options.guide_every_steps == 0) {
      guide.emplace(map, result.goal_m, options.cost_to_go);
    }
    const TraversabilityMap view =
        map.Crop(s.x_m, s.y_m, options.window_half_m).Inflated(options.inflate_m, options.blur_m);
    const auto t0 = std::chrono::steady_clock::now();
    ASSIGN_OR_RETURN(MpcPlan plan, mpc.Plan({s, current, result.goal_m, &view, &*guide}));
    result.plan_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    result.plan_iterations.push_back(plan.stats.iterations);
    current = plan.first;
    const sim::Pose2D before = robot.pose;
    for (int i = 0; i < substeps && !robot.collided; ++i) {
      robot = sim::StepRobot(world, options.robot, robot, static_cast<float>(current.v_m_per_s),
                             static_cast<float>(current.omega_rad_per_s));
    }
    result.time_s += options.mpc.dt_s;
    result.path_m += std::hypot(robot.pose.x - before.x, robot.pose.y - before.y);
    result.path.push_back(robot.pose);
    if (robot.collided) {
      result.outcome = TrialOutcome::kCollision;
      return result;
    }
  }
  result.outcome = TrialOutcome::kTimeout;
  return result;
}

}  // namespace fedec::robot::nav
