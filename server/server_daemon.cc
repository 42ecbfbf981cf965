#include "server/server_daemon.h"

#include <malloc.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "common/base/descriptors.h"
#include "common/base/net_address.h"
#include "common/base/shutdown.h"
#include "common/models/presets.h"
#include "fmt/format.h"
#include "server/cluster_aggregator.h"
#include "server/connection_cap.h"
#include "server/crash_point.h"

namespace fedec::server {
namespace {

std::chrono::milliseconds Ms(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(std::llround(seconds * 1000)));
}

// test_wedge_file (a test-only config key, see server_daemon.h): while that file exists
// the accept loop stops here, neither accepting nor pinging the watchdog, as a deadlocked
// loop would. Inert when the key is empty.
void WedgeWhileTriggered(const std::string& path, base::ServiceNotifier* notifier) {
  if (path.empty() || ::access(path.c_str(), F_OK) != 0) return;
  notifier->SetStatus("test hook: main loop wedged while test_wedge_file exists");
  while (::access(path.c_str(), F_OK) == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  notifier->SetStatus("test hook: main loop resumed");
}

}  // namespace

StatusOr<FederationOptions> FederationOptionsFor(const ServerConfig& config) {
  FederationOptions options;
  options.policy.expected_robots = config.expected_robots;
  options.policy.min_robots = config.min_robots;
  options.policy.deadline = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(config.round_deadline_s));
  if (config.eps == "gap") {
    options.fed_ec.eps_rule = EpsRule::kGap;
  } else if (config.eps == "silhouette") {
    options.fed_ec.eps_rule = EpsRule::kSilhouette;
  } else if (config.eps != "auto") {
    options.fed_ec.eps = std::stod(config.eps);
  }
  options.fed_ec.min_pts = config.min_pts;
  options.fed_ec.threads = config.aggregation_threads;
  options.fed_ec.single_cluster = config.clustering == "fedavg";
  options.fed_ec.embedding_limits.dim = config.embedding_dim;
  options.fed_ec.update_limits.max_l2_norm = config.max_model_l2_norm;
  options.fed_ec.update_limits.max_delta_l2_norm = config.max_delta_l2_norm;
  options.fed_ec.update_limits.max_num_samples = config.max_num_samples;
  options.fed_ec.clip_delta_l2_norm = config.clip_delta_l2_norm;
  ASSIGN_OR_RETURN(options.fed_ec.aggregation, ParseAggregationRule(config.aggregation));
  options.fed_ec.trim_fraction = config.trim_fraction;
  options.max_model_sends = config.max_model_sends;
  options.max_concurrent_validations =
      static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  // The layout every upload must match: the preset's tensors (values unused).
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(config.model, 0));
  options.layout = model->ToModelState();
  return options;
}

ServerDaemon::ServerDaemon(ServerConfig config, base::Clock* clock)
    : config_(std::move(config)), clock_(clock), log_(base::Logger()) {}

ServerDaemon::~ServerDaemon() {
  stop_ = true;
  if (federation_) federation_->Shutdown();
  if (round_thread_.joinable()) round_thread_.join();
  if (loop_) loop_->Stop();
}

StatusOr<std::unique_ptr<ServerDaemon>> ServerDaemon::Start(const ServerConfig& config,
                                                            base::Clock* clock) {
  std::unique_ptr<ServerDaemon> d(new ServerDaemon(config, clock));
  ASSIGN_OR_RETURN(d->keys_, proto::ServerKeys::Load(config.keys));
  ASSIGN_OR_RETURN(FederationOptions options, FederationOptionsFor(config));
  options.metrics = &d->metrics_;
  StateStoreOptions store_options;
  ASSIGN_OR_RETURN(const CrashPointSpec crash_point, ParseCrashPoint(config.test_crash_point));
  store_options.crash_hook = CrashPointHook(crash_point);
  ASSIGN_OR_RETURN(d->store_, StateStore::Open(config.state_dir, std::move(store_options)));
  ASSIGN_OR_RETURN(d->federation_, Federation::Create(d->store_.get(), options, clock));
  d->metrics_.SetStoreSource([f = d->federation_.get()] {
    const GroupCommitStats g = f->group_commit_stats();
    const StateStore::SyncCounts c = f->store_sync_counts();
    return StoreFigures{g.batches, g.operations, g.max_batch, g.queued_s,
                        c.file_syncs, c.directory_syncs, c.sqlite_commits};
  });
  ASSIGN_OR_RETURN(base::HostPort listen, base::ParseHostPort(config.listen));
  ASSIGN_OR_RETURN(d->listener_, net::Listener::Bind(listen, /*backlog=*/1024));
  d->StartMetrics();
  d->BudgetDescriptors();
  RETURN_IF_ERROR(d->StartLoop());
  d->round_thread_ = std::thread([raw = d.get()] { raw->RoundLoop(); });
  d->log_.Info("listening on {}:{} for {} robots (model {}, clustering {}, {} keys)", listen.host,
               d->listener_.port(), config.expected_robots, config.model, config.clustering,
               d->keys_.entries().size());
  const int64_t model_bytes = 4 * options.layout.TotalElements();
  d->log_.Info("aggregation {}: at most {:.1f} MiB held per cluster being aggregated "
               "(a cluster of all {} robots, {:.1f} MiB models)",
               config.aggregation,
               AggregationMemoryBytes(options.fed_ec.aggregation, config.expected_robots,
                                      model_bytes) / 1048576.0,
               config.expected_robots, model_bytes / 1048576.0);
  return d;
}

int ServerDaemon::FileSlots() const {
  return config_.worker_threads + config_.aggregation_threads;
}

void ServerDaemon::BudgetDescriptors() {
  StatusOr<int> open = base::OpenDescriptorCount(::getpid());
  descriptors_at_start_ = open.ok() ? *open : 0;
  StatusOr<std::optional<int64_t>> raised =
      base::RaiseDescriptorLimit(
          DescriptorsWanted(config_.max_connections, descriptors_at_start_, FileSlots()));
  if (!raised.ok()) log_.Warning("{}", raised.status().ToString());
  const std::optional<int64_t> limit = base::CurrentDescriptorLimit().soft;
  const int cap = ConnectionCap(config_.max_connections, limit, descriptors_at_start_, FileSlots());
  if (cap < config_.max_connections) {
    log_.Warning(
        "descriptor limit {} ({} open): serving at most {} connections at once, not "
        "max_connections {}; raise LimitNOFILE / ulimit -n to serve more",
        *limit, descriptors_at_start_, cap, config_.max_connections);
  }
}

void ServerDaemon::StartMetrics() {
  if (config_.metrics_listen.empty()) return;
  StatusOr<base::HostPort> address = base::ParseHostPort(config_.metrics_listen);
  StatusOr<std::unique_ptr<MetricsHttpServer>> http =
      address.ok() ? MetricsHttpServer::Start(*address, [this] { return metrics_.Render(); })
                   : StatusOr<std::unique_ptr<MetricsHttpServer>>(address.status());
  if (!http.ok()) {
    log_.Error("serving without metrics: {}", http.status().ToString());
    return;
  }
  metrics_http_ = std::move(*http);
  log_.Info("metrics on http://{}:{}/metrics", address->host, metrics_http_->port());
}

void ServerDaemon::Fail(const Status& status) {
  {
    std::lock_guard<std::mutex> lock(fatal_mu_);
    if (fatal_.ok()) fatal_ = status;
  }
  log_.Error("fatal: {}; stopping", status.ToString());
  base::RequestShutdown();
}

void ServerDaemon::LogMemory(int64_t closed_round) {
  const struct mallinfo2 m = mallinfo2();
  constexpr double kMiB = 1048576.0;
  log_.Info("memory after round {}: {:.2f} MiB allocated ({:.2f} MiB of it mapped blocks, "
            "{:.2f} MiB SQLite), {:.2f} MiB free in the arenas",
            closed_round, static_cast<double>(m.uordblks + m.hblkhd) / kMiB,
            static_cast<double>(m.hblkhd) / kMiB, static_cast<double>(sqlite3_memory_used()) / kMiB,
            static_cast<double>(m.fordblks) / kMiB);
}

void ServerDaemon::RoundLoop() {
  while (!stop_.load()) {
    StatusOr<bool> closed = federation_->CloseRoundIfDue();
    if (!closed.ok()) {
      Fail(closed.status().WithContext("closing a round"));
      return;
    }
    if (*closed) {
      // The round's uploads, decodes and aggregation are freed: give the arenas' free
      // pages back, so that RSS follows what the server holds (see main.cc).
      const int64_t closed_round = federation_->open_round() - 1;
      loop_->NotifyRoundClosed(closed_round);  // Its waiting robots get their models.
      malloc_trim(0);
      LogMemory(closed_round);
      continue;
    }
    // Uploads notify the federation; polling at the federation's pace (at most 1 s, or
    // the deadline) keeps this thread simple.
    std::this_thread::sleep_for(std::min(federation_->TimeToNextCheck(),
                                         std::chrono::milliseconds(50)));
  }
}

Status ServerDaemon::StartLoop() {
  key_lookup_ = [this](const std::string& robot) { return keys_.Lookup(robot); };
  ConnectionLoopOptions options;
  options.timeouts.handshake = Ms(config_.handshake_timeout_s);
  options.timeouts.io = Ms(config_.io_timeout_s);
  options.heartbeat_interval = std::min(std::chrono::milliseconds(5000), Ms(config_.io_timeout_s) / 3);
  options.worker_threads = config_.worker_threads;
  options.max_model_sends = config_.max_model_sends;
  options.max_connections = config_.max_connections;
  options.descriptors_at_start = descriptors_at_start_;
  options.file_slots = FileSlots();
  options.latest_closed_round = federation_->open_round() - 1;
  ProtocolContext context{federation_.get(), &key_lookup_, &metrics_};
  ASSIGN_OR_RETURN(loop_, ConnectionLoop::Create(&listener_, context, options, clock_,
                                                 [this](const Status& s) { Fail(s); }));
  return OkStatus();
}

Status ServerDaemon::Run(base::ServiceNotifier* notifier) {
  notifier->Ready(fmt::format("serving on port {}, round {}", listener_.port(),
                              federation_->open_round()));
  while (!base::ShutdownRequested()) {
    WedgeWhileTriggered(config_.test_wedge_file, notifier);
    notifier->MaybePingWatchdog();
    loop_->RunOnce(std::min(notifier->max_block(), std::chrono::milliseconds(200)));
  }
  notifier->Stopping("stopping: closing connections");
  stop_ = true;
  federation_->Shutdown();
  if (round_thread_.joinable()) round_thread_.join();
  loop_->Stop();
  std::lock_guard<std::mutex> lock(fatal_mu_);
  return fatal_;
}

}  // namespace fedec::server
