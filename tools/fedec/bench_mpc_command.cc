// `fedec bench mpc [--json PATH] [--png PATH] [--seed S] [--trees N] [--max-steps N]`: the planning
// time of the navigation MPC per control step, measured in closed loop over a realistic scene, so
// that the 10 Hz target is a measurement rather than an assertion.
//
// Scene: a 40 x 30 m traversability grid at 0.1 m (the extent of a paper trial), ground mu
// in [0.6, 1] from smooth random patches, N trees (mu = 0 disks of radius 0.25-0.8 m) kept
// off the start and the goal, inflated by the robot's half-width as the planner reads it.
// The robot drives from (2, 15) to (38, 15) with the planner's model as the world until it
// is within 1.5 m of the goal. Every Plan call is timed on one thread (CHOLMOD's simplicial
// LDL' uses no BLAS threads). The same drive is repeated with the KKT system solved by
// Eigen's dense partial-pivot LU, the peer, and the ratio of medians is reported. --png
// draws the median and p95 CPU time per plan of both beside the 10 Hz budget (100 ms).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "robot/nav/mpc.h"
#include "tools/experiment/chart.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

using robot::nav::Control;
using robot::nav::GridSpec;
using robot::nav::Mpc;
using robot::nav::MpcOptions;
using robot::nav::State;
using robot::nav::TraversabilityMap;

constexpr double kReachedM = 1.5;

// CPU time of the calling thread: what the planner costs, unaffected by other processes
// taking the core (the machine is shared), unlike the wall time measured next to it.
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct Scene {
  TraversabilityMap truth;
  TraversabilityMap planner_view;
  State start;
  Eigen::Vector2d goal;
};

Scene MakeScene(uint64_t seed, int trees) {
  const GridSpec spec{
      .origin_x_m = 0, .origin_y_m = 0, .resolution_m = 0.1, .cols = 400, .rows = 300};
  TraversabilityMap truth(spec, 1.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0, 6.3), unit(0, 1);
  const double p1 = phase(rng), p2 = phase(rng);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      const Eigen::Vector2d p = truth.CellCenter(c, r);
      const double patch = std::sin(0.4 * p.x() + p1) * std::cos(0.33 * p.y() + p2);
      truth.SetCell(c, r, 0.8 + 0.2 * patch);
    }
  }
  const Eigen::Vector2d start(2, 15), goal(38, 15);
  for (int placed = 0; placed < trees;) {
    const Eigen::Vector2d at(4 + 32 * unit(rng), 2 + 26 * unit(rng));
    const double radius = 0.25 + 0.55 * unit(rng);
    if ((at - start).norm() < 3 || (at - goal).norm() < 3) continue;
    truth.FillDisk(at.x(), at.y(), radius, 0.0);
    ++placed;
  }
  TraversabilityMap view = truth.Inflated(0.3, 0.3);
  return {std::move(truth), std::move(view), {start.x(), start.y(), 0}, goal};
}

struct Drive {
  std::vector<double> plan_ms;      // Wall time.
  std::vector<double> plan_cpu_ms;  // CPU time of this thread.
  std::vector<double> iterations;
  bool reached = false;
  int steps = 0;
  double path_m = 0;
  double lowest_true_mu = 1;  // Under the robot's centre along the driven path.
};

StatusOr<Drive> RunDrive(const Scene& scene, const MpcOptions& options, int max_steps) {
  Mpc mpc(options);
  Drive d;
  State s = scene.start;
  Control current;
  for (; d.steps < max_steps; ++d.steps) {
    if ((Eigen::Vector2d(s.x_m, s.y_m) - scene.goal).norm() < kReachedM) {
      d.reached = true;
      break;
    }
    const double cpu0 = ThreadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    StatusOr<robot::nav::MpcPlan> plan = mpc.Plan({s, current, scene.goal, &scene.planner_view});
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu1 = ThreadCpuMs();
    if (!plan.ok()) return plan.status();
    d.plan_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    d.plan_cpu_ms.push_back(cpu1 - cpu0);
    d.iterations.push_back(plan->stats.iterations);
    current = plan->first;
    const State next = robot::nav::Step(s, current, options.traction, options.dt_s);
    d.path_m += std::hypot(next.x_m - s.x_m, next.y_m - s.y_m);
    s = next;
    d.lowest_true_mu = std::min(d.lowest_true_mu, scene.truth.Sample(s.x_m, s.y_m).mu);
  }
  return d;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(std::ceil(q * v.size())) - (q > 0 ? 1 : 0);
  return v[std::min(i, v.size() - 1)];
}

nlohmann::json Summary(const Drive& d) {
  double mean_iterations = 0;
  for (double i : d.iterations) mean_iterations += i / std::max<size_t>(1, d.iterations.size());
  return {{"reached", d.reached},
          {"steps", d.steps},
          {"path_m", d.path_m},
          {"lowest_true_mu_on_path", d.lowest_true_mu},
          {"plan_ms_median", Quantile(d.plan_ms, 0.5)},
          {"plan_ms_p95", Quantile(d.plan_ms, 0.95)},
          {"plan_ms_max", Quantile(d.plan_ms, 1.0)},
          {"plan_cpu_ms_median", Quantile(d.plan_cpu_ms, 0.5)},
          {"plan_cpu_ms_p95", Quantile(d.plan_cpu_ms, 0.95)},
          {"iterations_median", Quantile(d.iterations, 0.5)},
          {"iterations_p95", Quantile(d.iterations, 0.95)},
          {"iterations_mean", mean_iterations}};
}

// Median and p95 CPU ms per plan of each solver beside the 10 Hz control budget.
Status WriteBudgetChart(const std::string& path, const nlohmann::json& out) {
  experiment::BarChart chart;
  chart.title = fmt::format("MPC plan time, {} trees: CPU ms per plan vs the 10 Hz budget",
                            out["scene"]["trees"].get<int>());
  chart.y_label = "ms per plan (one core)";
  for (const char* solver : {"cholmod", "dense_lu"}) {
    for (const char* q : {"median", "p95"}) {
      const double ms = out[solver][fmt::format("plan_cpu_ms_{}", q)].get<double>();
      chart.categories.push_back(fmt::format("{} {}", solver, q));
      chart.values.push_back(ms);
      chart.value_labels.push_back(fmt::format("{:.2f} ms", ms));
    }
  }
  chart.categories.push_back("10 Hz budget");
  chart.values.push_back(100.0);
  chart.value_labels.push_back("100 ms");
  return experiment::WriteBarChart(path, chart);
}

}  // namespace

int RunBenchMpc(int argc, char** argv) {
  std::string json_path, png_path;
  int64_t seed = 1;
  int trees = 40, max_steps = 800;
  base::ConfigSchema schema("fedec bench mpc",
                            "Time the navigation MPC per control step in closed loop over a "
                            "40 x 30 m scene with trees; CHOLMOD against a dense LU peer.",
                            /*with_config_file=*/false);
  schema.String("json", &json_path, "also write the results as JSON to this file");
  schema.String("png", &png_path, "also draw the plan times beside the 10 Hz budget here");
  schema.Int("seed", &seed, 0, 1'000'000'000, "seed of the scene");
  schema.Int("trees", &trees, 0, 200, "number of trees (mu = 0 disks) in the scene");
  schema.Int("max_steps", &max_steps, 1, 100'000, "stop a drive after this many 0.1 s steps");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;

  const Scene scene = MakeScene(static_cast<uint64_t>(seed), trees);
  MpcOptions options;
  nlohmann::json out = {
      {"scene", {{"size_m", {40, 30}}, {"resolution_m", 0.1}, {"trees", trees}, {"seed", seed}}},
      {"horizon_steps", options.horizon_steps},
      {"dt_s", options.dt_s},
      {"threads", 1}};
  for (const auto& [name, solver] : {std::pair{"cholmod", robot::nav::KktSolver::kCholmod},
                                     std::pair{"dense_lu", robot::nav::KktSolver::kDenseLu}}) {
    options.solver = solver;
    std::fprintf(stderr, "fedec bench mpc: driving with the %s KKT solver...\n", name);
    StatusOr<Drive> d = RunDrive(scene, options, max_steps);
    if (!d.ok()) {
      std::fprintf(stderr, "fedec bench mpc: %s\n", d.status().ToString().c_str());
      return 1;
    }
    out[name] = Summary(*d);
    std::printf(
        "%-8s reached %-3s in %4d steps; plan wall ms median %.3f p95 %.3f max %.3f; "
        "cpu ms median %.3f p95 %.3f; iterations median %.0f p95 %.0f\n",
        name, d->reached ? "yes" : "no", d->steps, Quantile(d->plan_ms, 0.5),
        Quantile(d->plan_ms, 0.95), Quantile(d->plan_ms, 1.0), Quantile(d->plan_cpu_ms, 0.5),
        Quantile(d->plan_cpu_ms, 0.95), Quantile(d->iterations, 0.5),
        Quantile(d->iterations, 0.95));
  }
  const double cholmod_median = out["cholmod"]["plan_ms_median"];
  out["plan_ms_median"] = cholmod_median;
  out["plan_ms_p95"] = out["cholmod"]["plan_ms_p95"];
  out["iterations_median"] = out["cholmod"]["iterations_median"];
  out["rate_hz_at_p95"] = 1000.0 / std::max(1e-9, out["cholmod"]["plan_ms_p95"].get<double>());
  out["ratio_dense_over_cholmod_median"] =
      out["dense_lu"]["plan_ms_median"].get<double>() / std::max(1e-9, cholmod_median);
  out["ratio_dense_over_cholmod_cpu_median"] =
      out["dense_lu"]["plan_cpu_ms_median"].get<double>() /
      std::max(1e-9, out["cholmod"]["plan_cpu_ms_median"].get<double>());
  std::printf("CHOLMOD p95 %.3f ms = %.0f Hz; dense LU / CHOLMOD median ratio %.2f\n",
              out["plan_ms_p95"].get<double>(), out["rate_hz_at_p95"].get<double>(),
              out["ratio_dense_over_cholmod_median"].get<double>());
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, out.dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec bench mpc: %s\n", s.ToString().c_str()), 1;
  }
  if (!png_path.empty()) {
    Status s = WriteBudgetChart(png_path, out);
    if (!s.ok()) return std::fprintf(stderr, "fedec bench mpc: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
