// `fedec bench fleet --robots N --model PRESET [--rate-mbps R] [--rounds K] --json OUT`:
// one process simulating N robots (tools/bench_fleet/fleet_sim.h) against a real
// fedec-server child on loopback, started with a generated key file and state directory
// in a temporary directory and measured from outside (/proc: CPU time, peak RSS, threads,
// open descriptors) and through its /metrics endpoint (DBSCAN and aggregation seconds).
// Reports the median round time over K rounds, and how long a joining robot waits for
// its first model. Raises RLIMIT_NOFILE to its hard limit first (the server inherits it).
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/base/allocator_policy.h"
#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "tests/support/child_process.h"
#include "tests/support/daemon_args.h"
#include "tests/support/daemon_process.h"
#include "tests/support/server_process.h"
#include "tools/bench_fleet/fleet_sim.h"
#include "tools/fedec/commands.h"
#include "tools/fedec/json_command.h"

namespace fedec::tools {
namespace {

using std::chrono::milliseconds;

struct Flags {
  bench::FleetOptions fleet;
  int rounds = 3;
  double round_deadline_s = 300;
  int max_model_sends = 32;
  int worker_threads = 16;
  int aggregation_threads = 2;
  std::string server_binary;
  std::string server_log_level = "info";
  std::string work_dir;
  bool keep = false;
  std::string json;
};

base::ConfigSchema MakeSchema(Flags* f) {
  base::ConfigSchema schema("fedec bench fleet",
                            "N simulated robots, each with its own connection, key, embedding "
                            "and update, against a real fedec-server on loopback.",
                            /*with_config_file=*/false);
  schema.Int("robots", &f->fleet.robots, 1, 100000, "simulated robots (one connection each)");
  schema.Choice("model", &f->fleet.model, {"wayfast", "wayfast-lite", "badgr", "badgr-lite"},
                "model preset of the updates");
  schema.Double("rate_mbps", &f->fleet.rate_mbps, 0, 1e5,
                "each robot's upload rate in Mbit/s; 0 = unthrottled loopback");
  schema.Int("rounds", &f->rounds, 1, 1000, "rounds to run (the median is reported)");
  schema.Int("workers", &f->fleet.workers, 1, 4096, "client threads driving the robots");
  schema.Int("update_variants", &f->fleet.update_variants, 0, 4096,
             "distinct updates encoded per held model before each round, untimed, robot i "
             "sending variant i mod this (encoding is each real robot's own work); 0 = every "
             "robot encodes its own update inside the timed upload phase");
  schema.Int("environments", &f->fleet.environments, 1, 1000,
             "synthetic environments the robots' embeddings are grouped in");
  schema.Choice("codec", &f->fleet.codec, {"fp32", "fp16", "int8", "topk"},
                "the robots' update codec");
  schema.Double("round_deadline_s", &f->round_deadline_s, 1, 86400,
                "the server's round deadline (a round normally closes when all are in)");
  schema.Int("max_model_sends", &f->max_model_sends, 1, 100000, "the server's max_model_sends");
  schema.Int("worker_threads", &f->worker_threads, 1, 256, "the server's worker_threads");
  schema.Int("aggregation_threads", &f->aggregation_threads, 1, 256,
             "the server's aggregation_threads");
  schema.String("server_binary", &f->server_binary,
                "fedec-server to run (default: next to this fedec, or in the build tree)");
  schema.Choice("server_log_level", &f->server_log_level, {"debug", "info", "warning", "error"},
                "the server's log level (its log goes to the work directory)");
  schema.String("work_dir", &f->work_dir,
                "directory for keys, state and logs (default: a new "
                "one under /tmp, removed afterwards)");
  schema.Bool("keep", &f->keep, "keep the work directory");
  schema.String("json", &f->json, "write the results as JSON to this file");
  return schema;
}

StatusOr<std::string> FindServerBinary(const Flags& f) {
  if (!f.server_binary.empty()) return f.server_binary;
  StatusOr<std::string> found = testing::FindSiblingBinary("fedec-server", "server");
  if (found.ok()) return found;
  return NotFoundError(fmt::format("{}; pass --server-binary", found.status().message()));
}

Status RaiseFileLimit(int robots) {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) return ErrnoToStatus(errno, "getrlimit");
  limit.rlim_cur = limit.rlim_max;
  if (::setrlimit(RLIMIT_NOFILE, &limit) != 0) return ErrnoToStatus(errno, "setrlimit");
  const rlim_t needed = static_cast<rlim_t>(robots) + 256;
  if (limit.rlim_cur < needed) {
    return ResourceExhaustedError(fmt::format(
        "RLIMIT_NOFILE hard limit {} is below the {} descriptors {} robots need; raise it "
        "(ulimit -Hn, LimitNOFILE=)",
        limit.rlim_cur, needed, robots));
  }
  return OkStatus();
}

std::vector<std::string> ServerArgs(const Flags& f, const std::string& dir, uint16_t port,
                                    uint16_t metrics_port) {
  testing::ServerFlags s;
  s.listen = fmt::format("127.0.0.1:{}", port);
  s.state_dir = dir + "/state";
  s.keys = dir + "/keys.toml";
  s.model = f.fleet.model;
  s.expected_robots = f.fleet.robots;
  s.min_robots = std::max(1, f.fleet.robots / 2);
  s.round_deadline_s = f.round_deadline_s;
  s.embedding_dim = f.fleet.embedding_dim;
  s.io_timeout_s = 600;
  s.handshake_timeout_s = 10;
  s.metrics_listen = fmt::format("127.0.0.1:{}", metrics_port);
  s.log_level = f.server_log_level;
  s.extra = {"--max-connections", std::to_string(f.fleet.robots + 64), "--max-model-sends",
             std::to_string(f.max_model_sends), "--worker-threads",
             std::to_string(f.worker_threads), "--aggregation-threads",
             std::to_string(f.aggregation_threads)};
  return testing::ServerArgv(s);
}

// The 1-minute load average of the machine (the benchmark shares it).
double LoadAverage1m() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  double load = -1;
  if (f != nullptr) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

// A round's figures from the server's /metrics before and after it.
struct MetricsDelta {
  const std::string& before;
  const std::string& after;
  double operator()(const char* name) const {
    return testing::MetricValue(after, name).value_or(0) - testing::MetricValue(before, name).value_or(0);
  }
};

nlohmann::json StoreJson(const bench::RoundReport& r, const MetricsDelta& delta,
                         const std::string& metrics) {
  const double syncs = delta("fedec_store_syncs_total{kind=\"file\"}") +
                       delta("fedec_store_syncs_total{kind=\"directory\"}") +
                       delta("fedec_store_syncs_total{kind=\"sqlite_commit\"}");
  const double batches = delta("fedec_store_batches_total");
  const double ops = delta("fedec_store_batched_operations_total");
  const double uploads = std::max(1, r.uploads_ok);
  return {{"fsyncs", syncs},
          {"fsyncs_per_upload", syncs / uploads},
          {"sqlite_commits_per_upload", delta("fedec_store_syncs_total{kind=\"sqlite_commit\"}") / uploads},
          {"group_commit_batches", batches},
          {"group_commit_ops_per_batch", batches > 0 ? ops / batches : 0},
          {"group_commit_max_ops", testing::MetricValue(metrics, "fedec_store_batch_max_operations").value_or(-1)},
          {"group_commit_queued_ms_mean",
           ops > 0 ? 1000 * delta("fedec_store_queued_seconds_total") / ops : 0}};
}

// One round as measured: the fleet's report and the server's samples and metrics around it.
struct RoundMeasure {
  bench::RoundReport report;
  std::string metrics_before, metrics;
  testing::ProcessSample before, after;
  double load_before = 0, load_after = 0;  // The machine's 1-minute load average.
};

// What the rounds measured.
struct FleetRunResult {
  std::vector<RoundMeasure> rounds;
  bench::JoinReport join;  // After round 1.
  testing::ProcessSample first;  // Before round 1 (the start-up's CPU).
};

nlohmann::json RoundJson(const RoundMeasure& m, const Flags& f, int64_t params) {
  const bench::RoundReport& r = m.report;
  auto metric = [&](const char* name) { return testing::MetricValue(m.metrics, name).value_or(-1); };
  const double aggregation_s = metric("fedec_last_round_aggregation_seconds");
  // fp32 bytes averaged: every aggregated upload, decoded to fp32, once.
  const double fp32_gb = 4.0 * static_cast<double>(params) * r.uploads_ok / 1e9;
  return {{"round", r.round},
          {"client_encode_s", r.encode_s},
          {"seconds", r.seconds},
          {"upload_phase_s", r.upload_phase_s},
          {"models_phase_s", r.models_phase_s},
          {"uploads_ok", r.uploads_ok},
          {"delta_uploads", r.delta_uploads},
          {"failures", r.failures},
          {"errors", r.errors},
          {"clustered", r.clustered},
          {"clusters", r.clusters},
          {"upload_bytes", r.upload_bytes},
          {"dbscan_s", metric("fedec_last_round_dbscan_seconds")},
          {"aggregation_s", aggregation_s},
          {"aggregation_gb_per_s_per_core",
           aggregation_s > 0 ? fp32_gb / aggregation_s / f.aggregation_threads : 0},
          {"store", StoreJson(r, MetricsDelta{m.metrics_before, m.metrics}, m.metrics)},
          {"server_cpu_s", m.after.cpu_s - m.before.cpu_s},
          {"server_rss_mb", m.after.rss_mb},
          {"server_peak_rss_mb", m.after.peak_rss_mb},
          {"server_fds", m.after.open_fds},
          {"server_threads", m.after.threads},
          {"load_avg_1m_before", m.load_before},
          {"load_avg_1m", m.load_after}};
}

// Runs the rounds (and the join after round 1).
StatusOr<FleetRunResult> RunRounds(const Flags& f, bench::SimulatedFleet& fleet,
                                   testing::ServerProcess& server, const base::HostPort& address) {
  auto progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  FleetRunResult result;
  ASSIGN_OR_RETURN(result.first, server.Sample());
  testing::ProcessSample before = result.first;
  ASSIGN_OR_RETURN(std::string metrics_before, server.Scrape());
  for (int round = 1; round <= f.rounds; ++round) {
    RoundMeasure m;
    m.load_before = LoadAverage1m();
    ASSIGN_OR_RETURN(m.report, fleet.RunRound(round, address, progress));
    ASSIGN_OR_RETURN(m.after, server.Sample());
    ASSIGN_OR_RETURN(m.metrics, server.Scrape());
    m.load_after = LoadAverage1m();
    m.before = before;
    m.metrics_before = std::move(metrics_before);
    metrics_before = m.metrics;
    const bench::RoundReport& r = m.report;
    progress(
        fmt::format("round {}: {:.2f} s ({} clusters, {} noise, {} failures), server "
                    "cpu {:.2f} s, peak rss {:.0f} MB, {} fds",
                    round, r.seconds, r.clusters, r.uploads_ok - r.clustered, r.failures,
                    m.after.cpu_s - before.cpu_s, m.after.peak_rss_mb, m.after.open_fds));
    if (r.failures > 0) {
      return UnavailableError(
          fmt::format("round {}: {}", round, RoundJson(m, f, fleet.model_params()).dump()));
    }
    before = m.after;
    result.rounds.push_back(std::move(m));
    if (round == 1) {
      ASSIGN_OR_RETURN(result.join, fleet.Join(address));
      ASSIGN_OR_RETURN(before, server.Sample());
      ASSIGN_OR_RETURN(metrics_before, server.Scrape());
    }
  }
  return result;
}

nlohmann::json FleetJson(const Flags& f, int64_t params, const FleetRunResult& r) {
  std::vector<double> seconds, upload_s, models_s;
  int64_t fds_peak = 0, threads_peak = 0;
  nlohmann::json per_round = nlohmann::json::array();
  for (const RoundMeasure& m : r.rounds) {
    per_round.push_back(RoundJson(m, f, params));
    seconds.push_back(m.report.seconds);
    upload_s.push_back(m.report.upload_phase_s);
    models_s.push_back(m.report.models_phase_s);
    fds_peak = std::max(fds_peak, m.after.open_fds);
    threads_peak = std::max(threads_peak, m.after.threads);
  }
  const testing::ProcessSample& last = r.rounds.empty() ? r.first : r.rounds.back().after;
  return {{"robots", f.fleet.robots},
          {"model", f.fleet.model},
          {"params", params},
          {"codec", f.fleet.codec},
          {"rate_mbps", f.fleet.rate_mbps},
          {"rounds", f.rounds},
          {"workers", f.fleet.workers},
          {"update_variants", f.fleet.update_variants},
          {"environments", f.fleet.environments},
          {"max_model_sends", f.max_model_sends},
          {"per_round", per_round},
          {"join_s", r.join.seconds},
          {"join_cluster", r.join.cluster_id},
          {"join_model_bytes", r.join.model_bytes},
          {"round_s", seconds},
          {"round_s_median", base::Median(seconds)},
          {"upload_phase_s_median", base::Median(upload_s)},
          {"models_phase_s_median", base::Median(models_s)},
          {"worker_threads", f.worker_threads},
          {"aggregation_threads", f.aggregation_threads},
          {"server_peak_rss_mb", last.peak_rss_mb},
          {"server_cpu_s", last.cpu_s},
          {"server_cpu_s_startup", r.first.cpu_s},
          {"server_fds_peak", fds_peak},
          {"server_threads_peak", threads_peak}};
}

StatusOr<nlohmann::json> Run(const Flags& f) {
  // The simulated robots allocate and free model-sized blocks for every update and model,
  // as the server does: reused from the arenas, not mapped afresh each time.
  RETURN_IF_ERROR(base::ApplyAllocatorPolicy(base::AllocatorPolicy{}));
  RETURN_IF_ERROR(RaiseFileLimit(f.fleet.robots));
  ASSIGN_OR_RETURN(std::string binary, FindServerBinary(f));
  std::string dir = f.work_dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/fedec_bench_fleet_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) return ErrnoToStatus(errno, "mkdtemp");
    dir = tmpl;
  }
  RETURN_IF_ERROR(base::MakeDirectories(dir));
  bench::FleetOptions fleet_options = f.fleet;
  fleet_options.models_timeout =
      milliseconds(static_cast<int64_t>(f.round_deadline_s * 1000) + 60000);
  proto::ServerKeys keys;
  ASSIGN_OR_RETURN(std::unique_ptr<bench::SimulatedFleet> fleet,
                   bench::SimulatedFleet::Create(fleet_options, &keys));
  RETURN_IF_ERROR(keys.Save(dir + "/keys.toml"));
  ASSIGN_OR_RETURN(uint16_t port, testing::PickFreeLoopbackPort());
  ASSIGN_OR_RETURN(uint16_t metrics_port, testing::PickFreeLoopbackPort());
  ASSIGN_OR_RETURN(
      testing::ServerProcess server,
      testing::ServerProcess::Start(binary, ServerArgs(f, dir, port, metrics_port),
                                  dir + "/server.log", metrics_port, milliseconds(60000)));
  std::fprintf(stderr, "fedec-server pid %d on port %u, work dir %s\n", server.pid(), port,
               dir.c_str());
  StatusOr<FleetRunResult> ran = RunRounds(f, *fleet, server, {"127.0.0.1", port});
  const int64_t params = fleet->model_params();
  fleet.reset();  // Robots hang up before the server stops.
  Status stopped = server.Stop(milliseconds(30000));
  Status status = ran.ok() ? stopped : ran.status();
  nlohmann::json out;
  if (status.ok()) {
    out = FleetJson(f, params, *ran);
    ASSIGN_OR_RETURN(testing::ProcessSample self, testing::SampleProcess(::getpid()));
    out["client_peak_rss_mb"] = self.peak_rss_mb;
  }
  if (!f.keep && f.work_dir.empty() && status.ok()) {
    std::system(fmt::format("rm -rf '{}'", dir).c_str());
  } else {
    out["work_dir"] = dir;
  }
  if (!status.ok()) return status.WithContext(fmt::format("server log in {}/server.log", dir));
  return out;
}

}  // namespace

int RunBenchFleet(int argc, char** argv) {
  Flags f;
  base::ConfigSchema schema = MakeSchema(&f);
  return RunJsonCommand("fedec bench fleet", schema, argc, argv, &f.json, [&f] { return Run(f); });
}

}  // namespace fedec::tools
