// NavTrial: one closed-loop navigation run to a GPS goal in the synthetic world, the unit
// of the paper's Table III: render the camera, predict per-pixel traversability (the
// oracle or a model), project it onto the ground map, plan with the MPC, drive the sim
// robot (its own mu/nu of the terrain under it, its collisions) for one planning step,
// until the robot is within `reached_m` of the goal, touches an obstacle, or runs out of
// time. The MPC reads the map around the robot, inflated by its radius, and is guided by a
// cost-to-go over everything seen so far (cost_to_go.h). The camera is rendered, the
// model run and the planner's window cut from the map every `predict_every_steps` planning
// steps (a learnt model is slower than the planner); the MPC replans at every step over
// the window it has (it reaches window_half_m - predict_every_steps * v_max * dt ahead).
//
// RunSamplingTrial is the same loop for an action-conditioned model (BADGR): no map of
// the model's; every `predict_every_steps` steps it renders, has the SamplingPlanner's
// candidates (BADGR's 8 x 0.25 s actions) scored by the model on that frame, and drives
// the chosen sequence, each sim substep with the action of its time, until the next plan
// (the planner's warm start shifts by one action step, whatever the time in between).
//
// When the robot stands still short of the goal, RunTrial hands the wheel to a bounded
// recovery manoeuvre for a few seconds (stall_recovery.h), then back to the MPC.
//
// Thread-safety: RunTrial is a pure function of its arguments (the world is read-only).
#ifndef FEDEC_TOOLS_NAV_NAV_TRIAL_H_
#define FEDEC_TOOLS_NAV_NAV_TRIAL_H_

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "common/base/statusor.h"
#include "robot/nav/cost_to_go.h"
#include "robot/nav/geodesy.h"
#include "robot/nav/mpc.h"
#include "robot/nav/sampling_planner.h"
#include "robot/nav/stall_recovery.h"
#include "tools/sim/camera.h"
#include "tools/sim/renderer.h"
#include "tools/sim/robot.h"
#include "tools/sim/world.h"

namespace fedec::nav {

enum class TrialOutcome { kReached, kCollision, kTimeout };
const char* TrialOutcomeName(TrialOutcome outcome);

struct TrialSpec {
  sim::Pose2D start;
  robot::nav::GeodeticPoint goal;   // The GPS goal.
  robot::nav::GeodeticPoint datum;  // The GPS position of the world's origin (x east, y north).
  double timeout_s = 120;
};

struct NavTrialOptions {
  robot::nav::MpcOptions mpc;
  sim::CameraSpec camera;
  sim::RobotSpec robot;
  double reached_m = 1.5;
  double map_resolution_m = 0.1;
  double window_half_m = 6.0;  // Of the map window the planner reads around the robot.
  double inflate_m = 0.3;      // The robot's radius.
  double blur_m = 0.3;
  // The global guidance, over everything seen so far (RunTrial): at the map's resolution,
  // over the map inflated by the body's radius + 0.05 m (so that it leads only through
  // gaps the body passes) and into the goal circle (docs/navigation.md, "The guide at the
  // map's resolution").
  robot::nav::CostToGoOptions cost_to_go = {.resolution_m = 0.1, .goal_radius_m = 1.25};
  double guide_clearance_m = 0.35;  // 0: over the raw map.
  // False: the MPC's goal term is the straight-line distance (the stall recovery still
  // reads the cost-to-go), to separate what the guide adds.
  bool mpc_guide = true;
  int guide_every_steps = 5;    // Recomputed this often (0.5 s).
  int predict_every_steps = 1;  // Render and predict this often.
  robot::nav::StallRecoveryOptions
      recovery;  // RunTrial only: what it does when the MPC stands still.
};

// Per-pixel traversability (row-major, the frame's size, NaN = no prediction) of a frame.
using TraversabilityPredictor = std::function<StatusOr<std::vector<float>>(const sim::Frame&)>;

// A sequence the sampling planner chose, from the state it was planned at.
struct DrivenPlan {
  robot::nav::State start;
  robot::nav::ControlSequence controls;
  double p_collision = 0;  // The planner's (SamplingPlan::p_collision).
};

struct TrialResult {
  TrialOutcome outcome = TrialOutcome::kTimeout;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  // The goal in the world frame.
  std::vector<sim::Pose2D> path;                     // After each planning step.
  int collided_obstacle = -1;  // Index into the world's obstacles for kCollision.
  int steps = 0;
  double time_s = 0;  // Simulated.
  double path_m = 0;
  std::vector<double> plan_ms;     // Wall time of each Plan call (the sampling planner's
                                   // includes the render and the model's scoring).
  std::vector<double> predict_ms;  // Wall time of each render + prediction (MPC loop).
  std::vector<int> plan_iterations;
  int recoveries = 0;              // RunTrial's stall recoveries (stall_recovery.h).
  std::vector<DrivenPlan> driven;  // Every plan of the sampling loop (empty for the MPC).
};

// REQUIRES: options.mpc.dt_s is a whole multiple of options.robot.dt_s.
StatusOr<TrialResult> RunTrial(const sim::World& world, const TrialSpec& spec,
                               const NavTrialOptions& options,
                               const TraversabilityPredictor& predict, uint64_t render_seed);

// p_collision[i * H + t], the probability that candidates[i] (H controls) collides at or
// before step t, seen from `frame` (the latest rendered) at `start`.
using FrameCollisionScorer = std::function<Status(
    const sim::Frame& frame, const robot::nav::State& start,
    std::span<const robot::nav::ControlSequence> candidates, std::span<double> p_collision)>;

// The BADGR loop: the loop steps options.mpc.dt_s (predict_every_steps counts them); the
// rest of options.mpc is unused (the sampler's limits and traction are in `sampling`).
// REQUIRES: options.mpc.dt_s and sampling.dt_s are whole multiples of options.robot.dt_s.
StatusOr<TrialResult> RunSamplingTrial(const sim::World& world, const TrialSpec& spec,
                                       const NavTrialOptions& options,
                                       const robot::nav::SamplingOptions& sampling,
                                       const FrameCollisionScorer& score, uint64_t render_seed);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_NAV_TRIAL_H_
