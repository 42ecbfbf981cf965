// `fedec nav --world forest|park|parking --oracle|--model FILE [--preset P] --trials N
//  --seed S [--json OUT] [--png-dir DIR] [--max-trial-s S] [--goal-distance-m D] [--predict-every
//  K]
//  [--height H --width W] [--threads T]`: closed-loop navigation trials to GPS goals in a
// synthetic world (the paper's Table III). Each trial starts the robot on the west side of
// the world and gives it a GPS goal about --goal-distance-m (30) east; it renders, predicts,
// projects, plans and drives (tools/nav/nav_trial.h) until it is within 1.5 m of the goal,
// collides, or times out, and draws its path over the world into a PNG (the paper's Fig. 4).
//
// --oracle reads the world's true traversability for each rendered pixel instead of a model's
// prediction, which separates planning failures from learning failures; with
// --oracle-sampling it drives the BADGR loop instead, each candidate scored 1 if the sim
// robot driving it would collide, else 0 (a perfect BADGR). --model FILE loads a
// trained weight blob (robot/nav/nav_model.h; the preset is inferred from its layout unless
// --preset is given): a WayFAST model predicts the per-pixel traversability the MPC plans
// over (wayfast_predictor.h), a BADGR model scores the sampling planner's candidate action
// sequences (badgr_scorer.h). The camera renders at --height x --width, which should be the
// fleet's data size (fleet.json), what the model was trained on.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
#include "common/nn/parallel.h"
#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "tools/nav/nav_trial.h"
#include "tools/nav/travel_time_bound.h"
#include "tools/nav/trial_driver.h"
#include "tools/nav/trial_png.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

// The GPS position of every synthetic world's origin (the paper's robots ran at Urbana, IL).
constexpr robot::nav::GeodeticPoint kDatum{40.1106, -88.2073, 220.0};

struct NavFlags {
  std::string world = "forest";
  std::string model;
  std::string preset;  // Empty: inferred from the file.
  bool oracle = false;
  bool oracle_sampling = false;  // The sampling planner with the collision oracle.
  int height = 96;               // The render size: the fleet's default (sim::FleetSpec).
  int width = 128;
  int predict_every = 1;
  int threads = 1;
  int badgr_random_samples = 256;
  bool sampling_no_memory = false;  // The BADGR planner without its collision memory.
  bool no_recovery = false;         // The MPC loop without its stall recovery.
  bool no_guide = false;            // The MPC with the straight-line goal distance.
  std::string badgr_drive = "cheapest";
  double badgr_temperature = 1.0;
  // < 0: the rules for the scorer (robot::nav::WithLearntScorerRules for a model, the planner's
  // defaults for the collision oracle).
  int badgr_risk_neighbours = -1;
  double badgr_memory_p = -1;
  int badgr_memory_hits = -1;
  std::string badgr_speed_rule = "distance";
  double badgr_prior = 0.1;
  double badgr_collision_weight = 50;
  double obstacle_mu = -1;  // < 0: the planner's defaults.
  double blocked_mu = -1;
  std::string guide_metric = "weighted";
  // The trial driver's defaults, read from it so that the flags cannot drift from them.
  double guide_resolution_m = nav::NavTrialOptions{}.cost_to_go.resolution_m;
  double guide_clearance_m = nav::NavTrialOptions{}.guide_clearance_m;
  double guide_goal_radius_m = nav::NavTrialOptions{}.cost_to_go.goal_radius_m;
  int trials = 5;
  int64_t seed = 1;
  std::string json_path;
  std::string png_dir;
  std::string tag;         // Of the PNG names; empty: "oracle" or the model file's stem.
  double max_trial_s = 0;  // 0: three times the straight-line time plus 30 s.
  double goal_distance_m = 30;
};

// A start on the west side and a goal ~distance_m east (+-2 m; each up to 0.4 distance_m
// north or south), both clear of obstacles by 0.5 m.
StatusOr<nav::TrialSpec> MakeTrial(const sim::World& world, const nav::NavTrialOptions& o,
                                   sim::Rng rng, double distance_m, double max_trial_s) {
  auto clear = [&](double x, double y) {
    return world.TouchedObstacle(static_cast<float>(x), static_cast<float>(y),
                                 o.robot.radius_m + 0.5f, o.robot.height_m) < 0;
  };
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double half = distance_m / 2, lateral = 0.4 * distance_m;
    const double sx = -half + rng.Uniform(-2, 2), sy = rng.Uniform(-lateral, lateral);
    const double gx = half + rng.Uniform(-2, 2), gy = rng.Uniform(-lateral, lateral);
    if (!clear(sx, sy) || !clear(gx, gy)) continue;
    ASSIGN_OR_RETURN(robot::nav::LocalFrame frame, robot::nav::LocalFrame::Create(kDatum));
    nav::TrialSpec t;
    t.start = {static_cast<float>(sx), static_cast<float>(sy),
               static_cast<float>(std::atan2(gy - sy, gx - sx))};
    t.goal = frame.ToGeodetic({gx, gy, 0.0});
    t.datum = kDatum;
    const double line_m = std::hypot(gx - sx, gy - sy);
    t.timeout_s = max_trial_s > 0 ? max_trial_s : 3 * line_m / o.mpc.limits.v_max_m_per_s + 30;
    return t;
  }
  return FailedPreconditionError("no obstacle-free start and goal found in 1000 draws in " +
                                 world.environment());
}

// The driver's settings from the flags (tools/nav/trial_driver.h).
nav::TrialDriverOptions DriverOptions(const NavFlags& flags) {
  nav::TrialDriverOptions d;
  d.oracle = flags.oracle;
  d.oracle_sampling = flags.oracle_sampling;
  d.model_path = flags.model;
  d.preset = flags.preset;
  d.sampling.random_samples = flags.badgr_random_samples;
  d.sampling.use_memory = !flags.sampling_no_memory;
  d.sampling.drive = flags.badgr_drive == "mean" ? robot::nav::SamplingDrive::kMppiMean
                                                 : robot::nav::SamplingDrive::kCheapest;
  d.sampling.temperature = flags.badgr_temperature;
  d.sampling.collision_weight = flags.badgr_collision_weight;
  d.risk_neighbours = flags.badgr_risk_neighbours;
  d.memory_p = flags.badgr_memory_p;
  d.memory_hits = flags.badgr_memory_hits;
  d.scorer.match_distance = flags.badgr_speed_rule == "distance";
  d.scorer.training_positive_rate = flags.badgr_prior;
  return d;
}

nav::NavTrialOptions TrialOptions(const NavFlags& flags) {
  nav::NavTrialOptions options;
  options.camera.height = flags.height;
  options.camera.width = flags.width;
  options.predict_every_steps = flags.predict_every;
  options.recovery.enabled = !flags.no_recovery;
  options.mpc_guide = !flags.no_guide;
  if (flags.obstacle_mu >= 0) options.mpc.weights.obstacle_mu = flags.obstacle_mu;
  if (flags.blocked_mu >= 0) options.cost_to_go.blocked_mu = flags.blocked_mu;
  options.cost_to_go.resolution_m = flags.guide_resolution_m;
  options.guide_clearance_m = flags.guide_clearance_m;
  options.cost_to_go.goal_radius_m = flags.guide_goal_radius_m;
  options.cost_to_go.metric = flags.guide_metric == "time" ? robot::nav::GuideMetric::kTravelTime
                                                           : robot::nav::GuideMetric::kWeightedLength;
  return options;
}

// One trial as the report shows it.
struct TrialRecord {
  int trial = 0;
  nav::TrialSpec spec;
  nav::TrialOutcome outcome = nav::TrialOutcome::kTimeout;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
  double time_s = 0, path_m = 0, wall_s = 0;
  double bound_s = 0;  // The travel-time bound; infinite when the goal is unreachable.
  int steps = 0, recoveries = 0;
  double plan_ms_median = 0, predict_ms_median = 0;
  std::string png;  // Empty: none written.
};

// What `fedec nav` measured over its trials.
struct NavRun {
  std::string model, preset;
  nav::NavTrialOptions options;
  int successes = 0, collisions = 0, timeouts = 0, recoveries = 0;
  int beyond_any_planner = 0;  // Trials whose travel-time bound exceeds their limit.
  std::vector<TrialRecord> trials;
  std::vector<double> plan_ms, predict_ms;  // Over every trial.
  nlohmann::json audit, in_loop_quality, driven_quality;  // The driver's own reports.
  double wall_s = 0;
};

std::string PngTag(const NavFlags& flags) {
  if (!flags.tag.empty()) return flags.tag;
  if (flags.oracle_sampling) return "collision-oracle";
  if (flags.oracle) return "oracle";
  return std::filesystem::path(flags.model).stem().string();
}

void CountOutcome(const TrialRecord& t, NavRun* run) {
  switch (t.outcome) {
    case nav::TrialOutcome::kReached: ++run->successes; break;
    case nav::TrialOutcome::kCollision: ++run->collisions; break;
    default: ++run->timeouts; break;
  }
  run->recoveries += t.recoveries;
  if (!(t.bound_s <= t.spec.timeout_s)) ++run->beyond_any_planner;
}

void PrintTrial(const NavFlags& flags, const TrialRecord& t) {
  std::printf(
      "trial %d/%d: %-9s after %5.1f s (fastest possible %5.1f s), %5.1f m driven, "
      "plan ms median %.2f, predict ms median %.1f, wall %.1f s\n",
      t.trial + 1, flags.trials, nav::TrialOutcomeName(t.outcome), t.time_s, t.bound_s, t.path_m,
      t.plan_ms_median, t.predict_ms_median, t.wall_s);
  std::fflush(stdout);
}

// Trial `i`: its start and goal, the drive, the travel-time bound and the PNG.
StatusOr<TrialRecord> RunOneTrial(const NavFlags& flags, const sim::World& world, int i,
                                  sim::Rng& rng, nav::TrialDriver& driver, NavRun* run) {
  const nav::NavTrialOptions& options = run->options;
  TrialRecord t;
  t.trial = i;
  ASSIGN_OR_RETURN(t.spec, MakeTrial(world, options, rng.Fork(1000 + i), flags.goal_distance_m,
                                     flags.max_trial_s));
  const auto started = std::chrono::steady_clock::now();
  ASSIGN_OR_RETURN(nav::TrialResult r, driver.Run(world, t.spec, options, rng.Next()));
  nav::TravelTimeOptions bound_options;
  bound_options.v_max_m_per_s = options.mpc.limits.v_max_m_per_s;
  bound_options.reached_m = options.reached_m;
  t.bound_s = nav::TravelTimeBound(world, options.robot, {t.spec.start.x, t.spec.start.y},
                                   r.goal_m, bound_options);
  t.wall_s = base::SecondsSince(started);
  t.outcome = r.outcome;
  t.goal_m = r.goal_m;
  t.time_s = r.time_s;
  t.path_m = r.path_m;
  t.steps = r.steps;
  t.recoveries = r.recoveries;
  t.plan_ms_median = base::Median(r.plan_ms);
  t.predict_ms_median = base::Median(r.predict_ms);
  run->plan_ms.insert(run->plan_ms.end(), r.plan_ms.begin(), r.plan_ms.end());
  run->predict_ms.insert(run->predict_ms.end(), r.predict_ms.begin(), r.predict_ms.end());
  if (!flags.png_dir.empty()) {
    t.png = fmt::format("{}/nav_{}_{}_trial{}.png", flags.png_dir, flags.world, PngTag(flags), i);
    RETURN_IF_ERROR(nav::WritePng(t.png, nav::DrawTrial(world, t.spec.start, r, options.reached_m)));
  }
  return t;
}

StatusOr<NavRun> RunTrials(const NavFlags& flags) {
  ASSIGN_OR_RETURN(sim::Environment env, sim::ParseEnvironment(flags.world));
  sim::Rng rng(static_cast<uint64_t>(flags.seed));
  const std::unique_ptr<sim::World> world = sim::BuildWorld(env, rng);
  NavRun run;
  run.options = TrialOptions(flags);
  ASSIGN_OR_RETURN(std::unique_ptr<nav::TrialDriver> driver,
                   nav::TrialDriver::Create(DriverOptions(flags), run.options));
  run.model = flags.oracle_sampling ? "collision-oracle" : flags.oracle ? "oracle" : flags.model;
  run.preset = driver->preset();
  const auto started = std::chrono::steady_clock::now();
  for (int i = 0; i < flags.trials; ++i) {
    ASSIGN_OR_RETURN(TrialRecord t, RunOneTrial(flags, *world, i, rng, *driver, &run));
    CountOutcome(t, &run);
    PrintTrial(flags, t);
    run.trials.push_back(std::move(t));
  }
  run.audit = driver->Audit();
  run.in_loop_quality = driver->InLoopCollisionQuality();
  run.driven_quality = driver->DrivenCollisionQuality();
  run.wall_s = base::SecondsSince(started);
  return run;
}

nlohmann::json TrialJson(const TrialRecord& t) {
  nlohmann::json j = {
      {"trial", t.trial},
      {"outcome", nav::TrialOutcomeName(t.outcome)},
      {"start_m", {t.spec.start.x, t.spec.start.y}},
      {"goal_m", {t.goal_m.x(), t.goal_m.y()}},
      {"goal_lat_deg", t.spec.goal.latitude_deg},
      {"goal_lon_deg", t.spec.goal.longitude_deg},
      {"time_s", t.time_s},
      {"time_limit_s", t.spec.timeout_s},
      {"time_bound_s", std::isfinite(t.bound_s) ? nlohmann::json(t.bound_s) : nullptr},
      {"path_m", t.path_m},
      {"steps", t.steps},
      {"recoveries", t.recoveries},
      {"wall_s", t.wall_s},
      {"plan_ms_median", t.plan_ms_median},
      {"predict_ms_median", t.predict_ms_median}};
  if (!t.png.empty()) j["png"] = t.png;
  return j;
}

nlohmann::json NavJson(const NavFlags& flags, const NavRun& run) {
  nlohmann::json per_trial = nlohmann::json::array();
  for (const TrialRecord& t : run.trials) per_trial.push_back(TrialJson(t));
  return {{"world", flags.world},
          {"model", run.model},
          {"preset", run.preset},
          {"trials", flags.trials},
          {"seed", flags.seed},
          {"render_height", flags.height},
          {"render_width", flags.width},
          {"predict_every_steps", flags.predict_every},
          {"goal_distance_m", flags.goal_distance_m},
          {"obstacle_mu", run.options.mpc.weights.obstacle_mu},
          {"blocked_mu", run.options.cost_to_go.blocked_mu},
          {"guide_metric", flags.guide_metric},
          {"guide_resolution_m", flags.guide_resolution_m},
          {"guide_clearance_m", flags.guide_clearance_m},
          {"guide_goal_radius_m", flags.guide_goal_radius_m},
          {"mpc_guide", !flags.no_guide},
          {"recovery", !flags.no_recovery},
          {"successes", run.successes},
          {"collisions", run.collisions},
          {"timeouts", run.timeouts},
          {"recoveries", run.recoveries},
          {"beyond_any_planner", run.beyond_any_planner},
          {"per_trial", std::move(per_trial)},
          {"plan_ms_median", base::Median(run.plan_ms)},
          {"plan_ms_p95", base::Quantile(run.plan_ms, 0.95)},
          {"predict_ms_median", base::Median(run.predict_ms)},
          {"prediction_vs_oracle", run.audit},
          {"collision_prediction_vs_oracle", run.in_loop_quality},
          {"driven_vs_oracle", run.driven_quality},
          {"wall_s", run.wall_s}};
}

void PrintNavSummary(const NavFlags& flags, const NavRun& run) {
  std::printf("%s, %s (%s): %d/%d reached, %d collisions, %d timeouts, %.0f s wall\n",
              flags.world.c_str(), run.model.c_str(), run.preset.c_str(), run.successes,
              flags.trials, run.collisions, run.timeouts, run.wall_s);
  if (const nlohmann::json& a = run.audit; !a.is_null()) {
    std::printf(
        "prediction vs oracle: ground |error| %.3f (signed %+.3f), obstacles mu_hat %.3f "
        "(%.0f %% below 0.15)\n",
        a["ground_mean_abs_error"].get<double>(), a["ground_mean_signed_error"].get<double>(),
        a["obstacle_mean_prediction"].get<double>(),
        100 * a["obstacle_share_below_obstacle_mu"].get<double>());
  }
  if (const nlohmann::json& q = run.in_loop_quality; !q.is_null()) {
    auto num = [&q](const char* k) { return q[k].is_null() ? NAN : q[k].get<double>(); };
    std::printf(
        "collision predictions vs the oracle on %lld candidates (%.1f %% collide): AUC "
        "%.3f, precision %.3f, recall %.3f at p >= 0.5\n",
        static_cast<long long>(q["pairs"].get<int64_t>()), 100 * num("positive_rate"), num("auc"),
        num("precision_at_0_5"), num("recall_at_0_5"));
  }
  if (const nlohmann::json& q = run.driven_quality; !q.is_null()) {
    std::printf(
        "driven sequences: %lld plans, %lld collide within 2 s by the oracle, mean p "
        "of those %.3f\n",
        static_cast<long long>(q["pairs"].get<int64_t>()),
        static_cast<long long>(q["positives"].get<int64_t>()),
        q["mean_p_collided"].is_null() ? NAN : q["mean_p_collided"].get<double>());
  }
}

void RegisterTrialFlags(base::ConfigSchema& schema, NavFlags& flags) {
  schema.Choice("world", &flags.world, {"forest", "park", "parking"}, "the synthetic world");
  schema.String("model", &flags.model,
                "a trained WayFAST or BADGR model: a weight blob (e.g. a robot's model.blob)");
  schema.String("preset", &flags.preset,
                "the model's preset; empty = inferred from the blob's tensor layout");
  schema.Bool("oracle", &flags.oracle, "use the world's true traversability instead of a model");
  schema.Bool("oracle_sampling", &flags.oracle_sampling,
              "with --oracle: drive BADGR's sampling planner, each candidate scored by whether "
              "the sim robot driving it collides (a perfect BADGR)");
  schema.Int("trials", &flags.trials, 1, 1000, "number of trials");
  schema.Int("seed", &flags.seed, 0, 1'000'000'000, "seed of the world and the trials");
  schema.String("json", &flags.json_path, "write the results as JSON to this file");
  schema.String("png_dir", &flags.png_dir,
                "write a top-down PNG of each trial here (default: the --json file's folder)");
  schema.Choice("guide_metric", &flags.guide_metric, {"time", "weighted"},
                "the cost-to-go's edge cost (robot/nav/cost_to_go.h): weighted length (default) or "
                "travel time");
  schema.Double("guide_resolution_m", &flags.guide_resolution_m, 0.1, 5,
                "cell size of the cost-to-go (robot/nav/cost_to_go.h)");
  schema.Double("guide_clearance_m", &flags.guide_clearance_m, 0, 2,
                "the cost-to-go runs over the map inflated by this radius, so that it routes "
                "only through gaps the body passes (0 = the raw map)");
  schema.Double("guide_goal_radius_m", &flags.guide_goal_radius_m, 0, 10,
                "the cost-to-go leads to every open cell within this radius of the goal, not "
                "to the goal point alone (0 = the goal point)");
  schema.String(
      "tag", &flags.tag,
      "the PNGs are nav_WORLD_TAG_trialI.png (default: oracle, or the model file's stem)");
  schema.Double("max_trial_s", &flags.max_trial_s, 0, 3600,
                "time limit of a trial; 0 = three times the straight-line time plus 30 s");
  schema.Double("goal_distance_m", &flags.goal_distance_m, 4, 50,
                "how far east of the start the goal lies (+-2 m), in a 60 x 60 m world");
  schema.Int("predict_every", &flags.predict_every, 1, 100,
             "render and run the model every K planning steps of 0.1 s (the MPC replans at "
             "every step; BADGR replans every K steps)");
  schema.Int("height", &flags.height, 8, 2048,
             "camera image height: the fleet's data size, what the model was trained on");
  schema.Int("width", &flags.width, 8, 4096, "camera image width (see --height)");
  schema.Int("threads", &flags.threads, 1, 256, "worker threads of the model's forward pass");
  schema.Double("obstacle_mu", &flags.obstacle_mu, -1, 1,
                "mu_hat below which the MPC's obstacle term starts (-1 = the default 0.15): a "
                "learnt model's obstacles are not predicted at 0");
  schema.Double("blocked_mu", &flags.blocked_mu, -1, 1,
                "mu_hat below which the cost-to-go treats a cell as blocked (-1 = 0.05)");
  schema.Bool("no_guide", &flags.no_guide,
              "the MPC's goal term is the straight-line distance, not the cost-to-go "
              "(robot/nav/cost_to_go.h; the stall recovery still follows it)");
  schema.Bool("no_recovery", &flags.no_recovery,
              "the MPC loop without its stall recovery (robot/nav/stall_recovery.h)");
}

void RegisterBadgrFlags(base::ConfigSchema& schema, NavFlags& flags) {
  schema.Int("badgr_random_samples", &flags.badgr_random_samples, 0, 4096,
             "BADGR: MPPI's random candidate sequences per plan, besides the arcs and the warm "
             "start (the reference draws 4096)");
  schema.Bool("sampling_no_memory", &flags.sampling_no_memory,
              "BADGR's planner without its memory of predicted collisions: the goal cost is the "
              "straight-line distance (robot/nav/sampling_planner.h)");
  schema.Choice("badgr_drive", &flags.badgr_drive, {"cheapest", "mean"},
                "BADGR: drive the cheapest candidate or MPPI's weighted mean (BADGR's)");
  schema.Double("badgr_temperature", &flags.badgr_temperature, 1e-3, 1e3,
                "BADGR: MPPI's temperature, in units of the cost (50 per unit of p)");
  schema.Int("badgr_risk_neighbours", &flags.badgr_risk_neighbours, -1, 256,
             "BADGR: a candidate's collision cost uses the largest p among it and its K "
             "nearest candidates in action space (robot/nav/candidate_risk.h); -1 = 8 with a "
             "model, 0 with --oracle-sampling");
  schema.Double("badgr_memory_p", &flags.badgr_memory_p, -1, 1,
                "BADGR: p at which a candidate's predicted collision counts as evidence for "
                "the collision memory; -1 = 0.1 with a model, 0.5 with --oracle-sampling");
  schema.Int("badgr_memory_hits", &flags.badgr_memory_hits, -1, 100,
             "BADGR: plans that must predict a collision in a memory cell before it is "
             "blocked (robot/nav/collision_memory.h); -1 = 3 with a model, 1 with "
             "--oracle-sampling");
  schema.Choice("badgr_speed_rule", &flags.badgr_speed_rule, {"clamp", "distance"},
                "BADGR: a step slower than the fleet's 0.75 m/s gets the model's p at the "
                "distance driven (default; robot/nav/badgr_scorer.h) or at 0.75 m/s (clamp)");
  schema.Double(
      "badgr_prior", &flags.badgr_prior, 0, 0.99,
      "BADGR: the share of colliding steps in the training data; the class-balanced "
      "model's logits are shifted to that prior (0 or 0.5: none; robot/nav/badgr_scorer.h)");
  schema.Double("badgr_collision_weight", &flags.badgr_collision_weight, 0, 1e4,
                "BADGR: the planner's cost of a certain collision, in metres of cost-to-go");
}

// The flags, checked; *exit is set for --help and the like.
StatusOr<NavFlags> ParseNavFlags(int argc, char** argv, bool* exit, int* exit_code) {
  NavFlags flags;
  base::ConfigSchema schema("fedec nav",
                            "Closed-loop navigation trials to GPS goals in a synthetic world "
                            "(the paper's Table III), with a PNG of each path.",
                            /*with_config_file=*/false);
  RegisterTrialFlags(schema, flags);
  RegisterBadgrFlags(schema, flags);
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  if (cl.exit) return flags;
  if (flags.oracle_sampling && !flags.oracle) {
    return InvalidArgumentError("--oracle-sampling goes with --oracle");
  }
  if (flags.oracle == !flags.model.empty()) {
    return InvalidArgumentError("give exactly one of --oracle and --model FILE");
  }
  if (flags.png_dir.empty() && !flags.json_path.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    if (dir.empty()) dir = std::filesystem::path(".");
    flags.png_dir = dir.string();
  }
  return flags;
}

}  // namespace

int RunNav(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<NavFlags> flags = ParseNavFlags(argc, argv, &exit, &exit_code);
  if (!flags.ok()) return std::fprintf(stderr, "fedec nav: %s\n", flags.status().ToString().c_str()), 2;
  if (exit) return exit_code;
  nn::SetNumThreads(flags->threads);
  StatusOr<NavRun> run = RunTrials(*flags);
  if (!run.ok()) return std::fprintf(stderr, "fedec nav: %s\n", run.status().ToString().c_str()), 1;
  PrintNavSummary(*flags, *run);
  if (!flags->json_path.empty()) {
    const nlohmann::json out = NavJson(*flags, *run);
    Status s = base::WriteFileAtomically(flags->json_path, out.dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
