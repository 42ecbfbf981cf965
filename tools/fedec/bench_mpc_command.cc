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
#include <tuple>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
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

nlohmann::json Summary(const Drive& d) {
  double mean_iterations = 0;
  for (double i : d.iterations) mean_iterations += i / std::max<size_t>(1, d.iterations.size());
  return {{"reached", d.reached},
          {"steps", d.steps},
          {"path_m", d.path_m},
          {"lowest_true_mu_on_path", d.lowest_true_mu},
          {"plan_ms_median", base::Quantile(d.plan_ms, 0.5)},
          {"plan_ms_p95", base::Quantile(d.plan_ms, 0.95)},
          {"plan_ms_max", base::Quantile(d.plan_ms, 1.0)},
          {"plan_cpu_ms_median", base::Quantile(d.plan_cpu_ms, 0.5)},
          {"plan_cpu_ms_p95", base::Quantile(d.plan_cpu_ms, 0.95)},
          {"iterations_median", base::Quantile(d.iterations, 0.5)},
          {"iterations_p95", base::Quantile(d.iterations, 0.95)},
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

struct MpcFlags {
  std::string json_path, png_path;
  int64_t seed = 1;
  int trees = 40, max_steps = 800;
};

StatusOr<MpcFlags> ParseMpcFlags(int argc, char** argv, bool* exit, int* exit_code) {
  MpcFlags f;
  base::ConfigSchema schema("fedec bench mpc",
                            "Time the navigation MPC per control step in closed loop over a "
                            "40 x 30 m scene with trees; CHOLMOD against a dense LU peer.",
                            /*with_config_file=*/false);
  schema.String("json", &f.json_path, "also write the results as JSON to this file");
  schema.String("png", &f.png_path, "also draw the plan times beside the 10 Hz budget here");
  schema.Int("seed", &f.seed, 0, 1'000'000'000, "seed of the scene");
  schema.Int("trees", &f.trees, 0, 200, "number of trees (mu = 0 disks) in the scene");
  schema.Int("max_steps", &f.max_steps, 1, 100'000, "stop a drive after this many 0.1 s steps");
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  return f;
}

// The same drive with each KKT solver.
struct MpcBenchResult {
  MpcOptions options;
  Drive cholmod, dense_lu;
};

void PrintDrive(const char* name, const Drive& d) {
  std::printf(
      "%-8s reached %-3s in %4d steps; plan wall ms median %.3f p95 %.3f max %.3f; "
      "cpu ms median %.3f p95 %.3f; iterations median %.0f p95 %.0f\n",
      name, d.reached ? "yes" : "no", d.steps, base::Median(d.plan_ms),
      base::Quantile(d.plan_ms, 0.95), base::Quantile(d.plan_ms, 1.0), base::Median(d.plan_cpu_ms),
      base::Quantile(d.plan_cpu_ms, 0.95), base::Median(d.iterations),
      base::Quantile(d.iterations, 0.95));
}

StatusOr<MpcBenchResult> RunMpcBench(const MpcFlags& f) {
  const Scene scene = MakeScene(static_cast<uint64_t>(f.seed), f.trees);
  MpcBenchResult r;
  for (const auto& [name, solver, drive] :
       {std::tuple{"cholmod", robot::nav::KktSolver::kCholmod, &r.cholmod},
        std::tuple{"dense_lu", robot::nav::KktSolver::kDenseLu, &r.dense_lu}}) {
    MpcOptions options = r.options;
    options.solver = solver;
    std::fprintf(stderr, "fedec bench mpc: driving with the %s KKT solver...\n", name);
    ASSIGN_OR_RETURN(*drive, RunDrive(scene, options, f.max_steps));
    PrintDrive(name, *drive);
  }
  return r;
}

nlohmann::json MpcJson(const MpcFlags& f, const MpcBenchResult& r) {
  const nlohmann::json cholmod = Summary(r.cholmod), dense = Summary(r.dense_lu);
  const double cholmod_median = cholmod["plan_ms_median"];
  return {
      {"scene", {{"size_m", {40, 30}}, {"resolution_m", 0.1}, {"trees", f.trees}, {"seed", f.seed}}},
      {"horizon_steps", r.options.horizon_steps},
      {"dt_s", r.options.dt_s},
      {"threads", 1},
      {"cholmod", cholmod},
      {"dense_lu", dense},
      {"plan_ms_median", cholmod_median},
      {"plan_ms_p95", cholmod["plan_ms_p95"]},
      {"iterations_median", cholmod["iterations_median"]},
      {"rate_hz_at_p95", 1000.0 / std::max(1e-9, cholmod["plan_ms_p95"].get<double>())},
      {"ratio_dense_over_cholmod_median",
       dense["plan_ms_median"].get<double>() / std::max(1e-9, cholmod_median)},
      {"ratio_dense_over_cholmod_cpu_median",
       dense["plan_cpu_ms_median"].get<double>() /
           std::max(1e-9, cholmod["plan_cpu_ms_median"].get<double>())}};
}

}  // namespace

int RunBenchMpc(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<MpcFlags> f = ParseMpcFlags(argc, argv, &exit, &exit_code);
  if (!f.ok()) return std::fprintf(stderr, "%s\n", f.status().ToString().c_str()), 2;
  if (exit) return exit_code;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "fedec bench mpc: %s\n", s.ToString().c_str());
    return 1;
  };
  StatusOr<MpcBenchResult> r = RunMpcBench(*f);
  if (!r.ok()) return fail(r.status());
  const nlohmann::json out = MpcJson(*f, *r);
  std::printf("CHOLMOD p95 %.3f ms = %.0f Hz; dense LU / CHOLMOD median ratio %.2f\n",
              out["plan_ms_p95"].get<double>(), out["rate_hz_at_p95"].get<double>(),
              out["ratio_dense_over_cholmod_median"].get<double>());
  if (!f->json_path.empty()) {
    Status s = base::WriteFileAtomically(f->json_path, out.dump(2) + "\n");
    if (!s.ok()) return fail(s);
  }
  if (!f->png_path.empty()) {
    Status s = WriteBudgetChart(f->png_path, out);
    if (!s.ok()) return fail(s);
  }
  return 0;
}

}  // namespace fedec::tools
