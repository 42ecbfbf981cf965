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

namespace nav = robot::nav;

// The GPS position of every synthetic world's origin (the paper's robots ran at Urbana, IL).
constexpr nav::GeodeticPoint kDatum{40.1106, -88.2073, 220.0};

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
  std::string badgr_drive = "cheapest";
  double badgr_temperature = 1.0;
  // < 0: the rules for the scorer (nav::WithLearntScorerRules for a model, the planner's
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
    ASSIGN_OR_RETURN(nav::LocalFrame frame, nav::LocalFrame::Create(kDatum));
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
  d.sampling.drive =
      flags.badgr_drive == "mean" ? nav::SamplingDrive::kMppiMean : nav::SamplingDrive::kCheapest;
  d.sampling.temperature = flags.badgr_temperature;
  d.sampling.collision_weight = flags.badgr_collision_weight;
  d.risk_neighbours = flags.badgr_risk_neighbours;
  d.memory_p = flags.badgr_memory_p;
  d.memory_hits = flags.badgr_memory_hits;
  d.scorer.match_distance = flags.badgr_speed_rule == "distance";
  d.scorer.training_positive_rate = flags.badgr_prior;
  return d;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

StatusOr<nlohmann::json> RunTrials(const NavFlags& flags) {
  ASSIGN_OR_RETURN(sim::Environment env, sim::ParseEnvironment(flags.world));
  sim::Rng rng(static_cast<uint64_t>(flags.seed));
  const std::unique_ptr<sim::World> world = sim::BuildWorld(env, rng);
  nav::NavTrialOptions options;
  options.camera.height = flags.height;
  options.camera.width = flags.width;
  options.predict_every_steps = flags.predict_every;
  options.recovery.enabled = !flags.no_recovery;
  if (flags.obstacle_mu >= 0) options.mpc.weights.obstacle_mu = flags.obstacle_mu;
  if (flags.blocked_mu >= 0) options.cost_to_go.blocked_mu = flags.blocked_mu;
  options.cost_to_go.metric = flags.guide_metric == "time" ? nav::GuideMetric::kTravelTime
                                                           : nav::GuideMetric::kWeightedLength;
  ASSIGN_OR_RETURN(std::unique_ptr<nav::TrialDriver> driver,
                   nav::TrialDriver::Create(DriverOptions(flags), options));
  const std::string model = flags.oracle_sampling ? "collision-oracle"
                            : flags.oracle        ? "oracle"
                                                  : flags.model;
  nlohmann::json out = {{"world", flags.world},
                        {"model", model},
                        {"preset", driver->preset()},
                        {"trials", flags.trials},
                        {"seed", flags.seed},
                        {"render_height", flags.height},
                        {"render_width", flags.width},
                        {"predict_every_steps", flags.predict_every},
                        {"goal_distance_m", flags.goal_distance_m},
                        {"obstacle_mu", options.mpc.weights.obstacle_mu},
                        {"blocked_mu", options.cost_to_go.blocked_mu},
                        {"guide_metric", flags.guide_metric},
                        {"successes", 0},
                        {"collisions", 0},
                        {"timeouts", 0},
                        {"recoveries", 0},
                        {"beyond_any_planner", 0},
                        {"per_trial", nlohmann::json::array()}};
  std::vector<double> plan_ms, predict_ms;
  const auto started = std::chrono::steady_clock::now();
  for (int i = 0; i < flags.trials; ++i) {
    ASSIGN_OR_RETURN(nav::TrialSpec spec, MakeTrial(*world, options, rng.Fork(1000 + i),
                                                    flags.goal_distance_m, flags.max_trial_s));
    const auto trial_started = std::chrono::steady_clock::now();
    ASSIGN_OR_RETURN(nav::TrialResult r, driver->Run(*world, spec, options, rng.Next()));
    nav::TravelTimeOptions bound_options;
    bound_options.v_max_m_per_s = options.mpc.limits.v_max_m_per_s;
    bound_options.reached_m = options.reached_m;
    const double bound_s = nav::TravelTimeBound(*world, options.robot, {spec.start.x, spec.start.y},
                                                r.goal_m, bound_options);
    if (!(bound_s <= spec.timeout_s))
      out["beyond_any_planner"] = out["beyond_any_planner"].get<int>() + 1;
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - trial_started).count();
    const char* outcome = nav::TrialOutcomeName(r.outcome);
    const char* counter = r.outcome == nav::TrialOutcome::kReached     ? "successes"
                          : r.outcome == nav::TrialOutcome::kCollision ? "collisions"
                                                                       : "timeouts";
    out[counter] = out[counter].get<int>() + 1;
    out["recoveries"] = out["recoveries"].get<int>() + r.recoveries;
    plan_ms.insert(plan_ms.end(), r.plan_ms.begin(), r.plan_ms.end());
    predict_ms.insert(predict_ms.end(), r.predict_ms.begin(), r.predict_ms.end());
    nlohmann::json t = {
        {"trial", i},
        {"outcome", outcome},
        {"start_m", {spec.start.x, spec.start.y}},
        {"goal_m", {r.goal_m.x(), r.goal_m.y()}},
        {"goal_lat_deg", spec.goal.latitude_deg},
        {"goal_lon_deg", spec.goal.longitude_deg},
        {"time_s", r.time_s},
        {"time_limit_s", spec.timeout_s},
        {"time_bound_s", std::isfinite(bound_s) ? nlohmann::json(bound_s) : nullptr},
        {"path_m", r.path_m},
        {"steps", r.steps},
        {"recoveries", r.recoveries},
        {"wall_s", wall_s},
        {"plan_ms_median", Quantile(r.plan_ms, 0.5)},
        {"predict_ms_median", Quantile(r.predict_ms, 0.5)}};
    if (!flags.png_dir.empty()) {
      const std::string tag = !flags.tag.empty()      ? flags.tag
                              : flags.oracle_sampling ? "collision-oracle"
                              : flags.oracle          ? "oracle"
                                             : std::filesystem::path(flags.model).stem().string();
      const std::string png =
          fmt::format("{}/nav_{}_{}_trial{}.png", flags.png_dir, flags.world, tag, i);
      RETURN_IF_ERROR(nav::WritePng(png, nav::DrawTrial(*world, spec.start, r, options.reached_m)));
      t["png"] = png;
    }
    std::printf(
        "trial %d/%d: %-9s after %5.1f s (fastest possible %5.1f s), %5.1f m driven, "
        "plan ms median %.2f, predict ms median %.1f, wall %.1f s\n",
        i + 1, flags.trials, outcome, r.time_s, bound_s, r.path_m, Quantile(r.plan_ms, 0.5),
        Quantile(r.predict_ms, 0.5), wall_s);
    std::fflush(stdout);
    out["per_trial"].push_back(std::move(t));
  }
  out["plan_ms_median"] = Quantile(plan_ms, 0.5);
  out["plan_ms_p95"] = Quantile(plan_ms, 0.95);
  out["predict_ms_median"] = Quantile(predict_ms, 0.5);
  out["prediction_vs_oracle"] = driver->Audit();
  out["collision_prediction_vs_oracle"] = driver->InLoopCollisionQuality();
  out["driven_vs_oracle"] = driver->DrivenCollisionQuality();
  out["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace

int RunNav(int argc, char** argv) {
  NavFlags flags;
  base::ConfigSchema schema("fedec nav",
                            "Closed-loop navigation trials to GPS goals in a synthetic world "
                            "(the paper's Table III), with a PNG of each path.",
                            /*with_config_file=*/false);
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
  schema.Int("badgr_random_samples", &flags.badgr_random_samples, 0, 4096,
             "BADGR: MPPI's random candidate sequences per plan, besides the arcs and the warm "
             "start (the reference draws 4096)");
  schema.Bool("sampling_no_memory", &flags.sampling_no_memory,
              "BADGR's planner without its memory of predicted collisions: the goal cost is the "
              "straight-line distance (robot/nav/sampling_planner.h)");
  schema.Bool("no_recovery", &flags.no_recovery,
              "the MPC loop without its stall recovery (robot/nav/stall_recovery.h)");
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
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (flags.oracle_sampling && !flags.oracle) {
    std::fprintf(stderr, "fedec nav: --oracle-sampling goes with --oracle\n");
    return 2;
  }
  if (flags.oracle == !flags.model.empty()) {
    std::fprintf(stderr, "fedec nav: give exactly one of --oracle and --model FILE\n");
    return 2;
  }
  nn::SetNumThreads(flags.threads);
  if (flags.png_dir.empty() && !flags.json_path.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    if (dir.empty()) dir = std::filesystem::path(".");
    flags.png_dir = dir.string();
  }
  StatusOr<nlohmann::json> out = RunTrials(flags);
  if (!out.ok()) return std::fprintf(stderr, "fedec nav: %s\n", out.status().ToString().c_str()), 1;
  std::printf("%s, %s (%s): %d/%d reached, %d collisions, %d timeouts, %.0f s wall\n",
              flags.world.c_str(), (*out)["model"].get<std::string>().c_str(),
              (*out)["preset"].get<std::string>().c_str(), (*out)["successes"].get<int>(),
              flags.trials, (*out)["collisions"].get<int>(), (*out)["timeouts"].get<int>(),
              (*out)["wall_s"].get<double>());
  if (const nlohmann::json& a = (*out)["prediction_vs_oracle"]; !a.is_null()) {
    std::printf(
        "prediction vs oracle: ground |error| %.3f (signed %+.3f), obstacles mu_hat %.3f "
        "(%.0f %% below 0.15)\n",
        a["ground_mean_abs_error"].get<double>(), a["ground_mean_signed_error"].get<double>(),
        a["obstacle_mean_prediction"].get<double>(),
        100 * a["obstacle_share_below_obstacle_mu"].get<double>());
  }
  if (const nlohmann::json& q = (*out)["collision_prediction_vs_oracle"]; !q.is_null()) {
    auto num = [&q](const char* k) { return q[k].is_null() ? NAN : q[k].get<double>(); };
    std::printf(
        "collision predictions vs the oracle on %lld candidates (%.1f %% collide): AUC "
        "%.3f, precision %.3f, recall %.3f at p >= 0.5\n",
        static_cast<long long>(q["pairs"].get<int64_t>()), 100 * num("positive_rate"), num("auc"),
        num("precision_at_0_5"), num("recall_at_0_5"));
  }
  if (const nlohmann::json& q = (*out)["driven_vs_oracle"]; !q.is_null()) {
    std::printf(
        "driven sequences: %lld plans, %lld collide within 2 s by the oracle, mean p "
        "of those %.3f\n",
        static_cast<long long>(q["pairs"].get<int64_t>()),
        static_cast<long long>(q["positives"].get<int64_t>()),
        q["mean_p_collided"].is_null() ? NAN : q["mean_p_collided"].get<double>());
  }
  if (!flags.json_path.empty()) {
    Status s = base::WriteFileAtomically(flags.json_path, out->dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
