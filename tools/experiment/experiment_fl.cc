// RunExperiment's federated runs: one fresh federation per run, over the transport.
#include <filesystem>
#include <system_error>

#include "common/fl/ipr.h"
#include "fmt/format.h"
#include "robot/update_encoder.h"
#include "server/server_config.h"
#include "server/server_daemon.h"
#include "tools/experiment/clustered_fl_run.h"
#include "tools/experiment/daemon_federation.h"
#include "tools/experiment/experiment_internal.h"
#include "tools/experiment/federation_link.h"
#include "tools/experiment/mode_checkpoint.h"

namespace fedec::experiment {
namespace {

// The server configuration of a run: fedec-server's defaults, the fleet's size as the
// expected robots (a round closes all-in) and the experiment's clustering flags.
server::ServerConfig ServerConfigFor(const Fleet& fleet, const ExperimentOptions& options,
                                     const std::string& state_dir) {
  server::ServerConfig config;
  config.state_dir = state_dir;
  config.model = options.model;
  config.expected_robots = static_cast<int>(fleet.robots.size());
  config.min_robots = config.expected_robots;
  // A round ends when every robot is in, however long training takes (the paper's sizes).
  config.round_deadline_s = 7 * 86400;
  config.eps = options.eps;
  config.min_pts = options.min_pts;
  config.embedding_dim = fleet.embedding_dim;
  config.log_level = "warning";
  return config;
}

StatusOr<std::unique_ptr<FederationLink>> MakeInproc(const server::ServerConfig& config) {
  ASSIGN_OR_RETURN(server::FederationOptions fed, server::FederationOptionsFor(config));
  return MakeInprocLink(std::move(fed), config.state_dir);
}

}  // namespace

ModeOutcome FromFederated(std::string name, const FederatedResult& fl, int local_epochs) {
  ModeOutcome m;
  m.name = std::move(name);
  m.epochs_per_round = local_epochs;
  m.epochs_total = local_epochs * static_cast<int>(fl.val_loss.size());
  m.val_loss = fl.val_loss;
  m.upload_bytes = fl.upload_bytes;
  m.download_bytes = fl.download_bytes;
  // The tcp transport counts the daemons' upload bytes only.
  if (m.download_bytes.empty()) m.download_bytes.assign(m.upload_bytes.size(), 0);
  m.first_round_bytes = fl.first_round_bytes;
  m.clusters = fl.clusters;
  m.seconds = fl.seconds;
  return m;
}

StatusOr<FederatedResult> RunFlMode(const Fleet& fleet, const ExperimentOptions& options,
                                    const FlRun& run) {
  static int runs = 0;
  const std::string tag = fmt::format("{}-E{}-{}", run.name, run.local_epochs, run.codec);
  const std::string state_dir = fmt::format("{}/{:02d}-{}", WorkDir(options), ++runs, tag);
  std::error_code ignored;
  std::filesystem::remove_all(state_dir, ignored);
  server::ServerConfig config = ServerConfigFor(fleet, options, state_dir + "/server");
  config.clustering = run.single_cluster ? "fedavg" : "fed_ec";
  FederatedOptions fo;
  fo.rounds = run.rounds;
  fo.local_epochs = run.local_epochs;
  fo.stop_at_loss = run.stop_at_loss;
  // "NAME@DENSITY" sweeps a top-k codec at another density than --topk-density.
  ASSIGN_OR_RETURN(fo.codec, robot::ParseUpdateCodec(run.codec, options.topk_density));
  fo.train = options.train;
  fo.init_seed = options.seed;
  fo.progress = Prefixed(options.progress, tag);
  const std::vector<const RobotData*> joiners =
      run.joins ? fleet.joiners : std::vector<const RobotData*>{};
  StatusOr<FederatedResult> result = InternalError("no transport ran");
  if (options.transport == "tcp") {
    DaemonFederationOptions daemons;
    daemons.server = config;
    daemons.server_binary = options.server_binary;
    daemons.robot_binary = options.robot_binary;
    daemons.work_dir = state_dir;
    daemons.upload_mbps = options.upload_mbps;
    daemons.embedder = options.embedder;
    daemons.subset_data = options.data_fraction < 1;
    result = RunDaemonFederation(fleet.robots, joiners, fleet.preset, fo, daemons);
  } else {
    StatusOr<std::unique_ptr<FederationLink>> link = MakeInproc(config);
    result = link.ok() ? RunFederated(fleet.robots, joiners, fleet.preset, link->get(), fo)
                       : StatusOr<FederatedResult>(link.status());
  }
  std::filesystem::remove_all(state_dir, ignored);
  if (!result.ok()) return result.status().WithContext("run " + tag);
  return result;
}

Status RunExtraModes(const Fleet& fleet, ExperimentResult* result) {
  const ExperimentOptions& o = result->options;
  for (const std::string& mode : o.extra_modes) {
    ClusteredFlOptions c;
    c.method = mode;
    c.ifca_models = o.ifca_models;
    c.cfl_warmup_rounds = o.cfl_warmup_rounds;
    c.cfl_split_ratio = o.cfl_split_ratio;
    c.fl.rounds = o.rounds;
    c.fl.local_epochs = o.local_epochs;
    ASSIGN_OR_RETURN(c.fl.codec, robot::ParseUpdateCodec(o.codec, o.topk_density));
    c.fl.train = o.train;
    c.fl.init_seed = o.seed;
    c.fl.progress = Prefixed(o.progress, mode);
    // The mode's outcome only: its models are not among the ones the experiment saves.
    auto train = [&]() -> StatusOr<ModeCheckpoint> {
      ASSIGN_OR_RETURN(FederatedResult fl, RunClusteredFl(fleet.robots, fleet.preset, c));
      return ModeCheckpoint{FromFederated(mode, fl, o.local_epochs), {}, {}, {}};
    };
    ASSIGN_OR_RETURN(ModeCheckpoint m, CheckpointedMode(o, mode, train));
    result->extra.push_back(std::move(m.outcome));
    std::vector<fl::RobotLosses> losses;
    for (size_t i = 0; i < fleet.robots.size(); ++i) {
      losses.push_back({result->extra.back().final_loss()[i], result->local.final_loss()[i]});
    }
    ASSIGN_OR_RETURN(double ipr, fl::IncentivizedParticipationRate(losses));
    result->extra_ipr.push_back(ipr);
  }
  return OkStatus();
}

}  // namespace fedec::experiment
