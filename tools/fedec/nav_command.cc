// `fedec nav --world forest|park|parking --oracle|--model FILE --trials N --seed S
//  [--json OUT] [--png-dir DIR] [--max-trial-s S]`: closed-loop navigation trials to GPS
// goals in a synthetic world (the paper's Table III). Each trial starts the robot on the west
// side of the world and gives it a GPS goal about 30 m east; it renders, predicts, projects,
// plans and drives (robot/nav/nav_trial.h) until it is within 1.5 m of the goal, collides,
// or times out, and draws its path over the world into a PNG (the paper's Fig. 4).
//
// --oracle reads the world's true traversability for each rendered pixel instead of a model's
// prediction, which separates planning failures from learning failures. --model FILE is
// refused for now: the WayFAST/BADGR inference path is not wired in yet.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/sim/environment.h"
#include "common/sim/rng.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "robot/nav/nav_trial.h"
#include "robot/nav/oracle_traversability.h"
#include "robot/nav/trial_png.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

namespace nav = robot::nav;

// The GPS position of every synthetic world's origin (the paper's robots ran at Urbana, IL).
constexpr nav::GeodeticPoint kDatum{40.1106, -88.2073, 220.0};

struct NavFlags {
  std::string world = "forest";
  std::string model;
  bool oracle = false;
  int trials = 5;
  int64_t seed = 1;
  std::string json_path;
  std::string png_dir;
  double max_trial_s = 0;  // 0: three times the straight-line time plus 30 s.
};

// A start on the west side and a goal ~30 m east, both clear of obstacles by 0.5 m.
StatusOr<nav::TrialSpec> MakeTrial(const sim::World& world, const nav::NavTrialOptions& o,
                                   sim::Rng rng, double max_trial_s) {
  auto clear = [&](double x, double y) {
    return world.TouchedObstacle(static_cast<float>(x), static_cast<float>(y),
                                 o.robot.radius_m + 0.5f, o.robot.height_m) < 0;
  };
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double sx = -15 + rng.Uniform(-2, 2), sy = rng.Uniform(-12, 12);
    const double gx = 15 + rng.Uniform(-2, 2), gy = rng.Uniform(-12, 12);
    if (!clear(sx, sy) || !clear(gx, gy)) continue;
    ASSIGN_OR_RETURN(nav::LocalFrame frame, nav::LocalFrame::Create(kDatum));
    nav::TrialSpec t;
    t.start = {static_cast<float>(sx), static_cast<float>(sy),
               static_cast<float>(std::atan2(gy - sy, gx - sx))};
    t.goal = frame.ToGeodetic({gx, gy, 0.0});
    t.datum = kDatum;
    const double distance_m = std::hypot(gx - sx, gy - sy);
    t.timeout_s = max_trial_s > 0 ? max_trial_s : 3 * distance_m / o.mpc.limits.v_max_m_per_s + 30;
    return t;
  }
  return FailedPreconditionError("no obstacle-free start and goal found in 1000 draws in " +
                                 world.environment());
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
  const nav::TraversabilityPredictor oracle = [&world](const sim::Frame& f) {
    return StatusOr<std::vector<float>>(nav::OracleTraversability(*world, f));
  };
  nlohmann::json out = {{"world", flags.world},   {"model", "oracle"},
                        {"trials", flags.trials}, {"seed", flags.seed},
                        {"successes", 0},         {"collisions", 0},
                        {"timeouts", 0},          {"per_trial", nlohmann::json::array()}};
  std::vector<double> plan_ms;
  for (int i = 0; i < flags.trials; ++i) {
    ASSIGN_OR_RETURN(nav::TrialSpec spec,
                     MakeTrial(*world, options, rng.Fork(1000 + i), flags.max_trial_s));
    ASSIGN_OR_RETURN(nav::TrialResult r, nav::RunTrial(*world, spec, options, oracle, rng.Next()));
    const char* outcome = nav::TrialOutcomeName(r.outcome);
    const char* counter = r.outcome == nav::TrialOutcome::kReached     ? "successes"
                          : r.outcome == nav::TrialOutcome::kCollision ? "collisions"
                                                                       : "timeouts";
    out[counter] = out[counter].get<int>() + 1;
    plan_ms.insert(plan_ms.end(), r.plan_ms.begin(), r.plan_ms.end());
    nlohmann::json t = {{"trial", i},
                        {"outcome", outcome},
                        {"start_m", {spec.start.x, spec.start.y}},
                        {"goal_m", {r.goal_m.x(), r.goal_m.y()}},
                        {"goal_lat_deg", spec.goal.latitude_deg},
                        {"goal_lon_deg", spec.goal.longitude_deg},
                        {"time_s", r.time_s},
                        {"path_m", r.path_m},
                        {"steps", r.steps},
                        {"plan_ms_median", Quantile(r.plan_ms, 0.5)}};
    if (!flags.png_dir.empty()) {
      const std::string png =
          fmt::format("{}/nav_{}_oracle_trial{}.png", flags.png_dir, flags.world, i);
      RETURN_IF_ERROR(nav::WritePng(png, nav::DrawTrial(*world, spec.start, r, options.reached_m)));
      t["png"] = png;
    }
    std::printf("trial %d/%d: %-9s after %5.1f s, %5.1f m driven, plan ms median %.2f\n", i + 1,
                flags.trials, outcome, r.time_s, r.path_m, Quantile(r.plan_ms, 0.5));
    std::fflush(stdout);
    out["per_trial"].push_back(std::move(t));
  }
  out["plan_ms_median"] = Quantile(plan_ms, 0.5);
  out["plan_ms_p95"] = Quantile(plan_ms, 0.95);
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
  schema.String("model", &flags.model, "a trained WayFAST/BADGR model (not wired in yet)");
  schema.Bool("oracle", &flags.oracle, "use the world's true traversability instead of a model");
  schema.Int("trials", &flags.trials, 1, 1000, "number of trials");
  schema.Int("seed", &flags.seed, 0, 1'000'000'000, "seed of the world and the trials");
  schema.String("json", &flags.json_path, "write the results as JSON to this file");
  schema.String("png_dir", &flags.png_dir,
                "write a top-down PNG of each trial here (default: the --json file's folder)");
  schema.Double("max_trial_s", &flags.max_trial_s, 0, 3600,
                "time limit of a trial; 0 = three times the straight-line time plus 30 s");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (flags.oracle == !flags.model.empty()) {
    std::fprintf(stderr, "fedec nav: give exactly one of --oracle and --model FILE\n");
    return 2;
  }
  if (!flags.oracle) {
    std::fprintf(stderr,
                 "fedec nav: --model %s: navigating with a learned model is not built yet "
                 "(the WayFAST/BADGR inference path is not wired into the planner); use "
                 "--oracle\n",
                 flags.model.c_str());
    return 2;
  }
  if (flags.png_dir.empty() && !flags.json_path.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    if (dir.empty()) dir = std::filesystem::path(".");
    flags.png_dir = dir.string();
  }
  StatusOr<nlohmann::json> out = RunTrials(flags);
  if (!out.ok()) return std::fprintf(stderr, "fedec nav: %s\n", out.status().ToString().c_str()), 1;
  std::printf("%s, oracle: %d/%d reached, %d collisions, %d timeouts\n", flags.world.c_str(),
              (*out)["successes"].get<int>(), flags.trials, (*out)["collisions"].get<int>(),
              (*out)["timeouts"].get<int>());
  if (!flags.json_path.empty()) {
    Status s = base::WriteFileAtomically(flags.json_path, out->dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
