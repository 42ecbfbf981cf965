// RunExperiment's federated runs: one fresh federation per run, over the transport.
#include <filesystem>
#include <system_error>

#include "fmt/format.h"
#include "robot/update_encoder.h"
#include "server/server_config.h"
#include "server/server_daemon.h"
#include "tools/experiment/experiment_internal.h"
#include "tools/experiment/tcp_link.h"

namespace fedec::experiment {
namespace {

constexpr const char* kFedAvgEps = "1e9";

// The server configuration of a run: fedec-server's defaults, the fleet's size as the
// expected robots (a round closes all-in) and the experiment's clustering flags.
server::ServerConfig ServerConfigFor(const Fleet& fleet, const ExperimentOptions& options,
                                     const std::string& state_dir) {
  server::ServerConfig config;
  config.state_dir = state_dir;
  config.model = options.model;
  config.expected_robots = static_cast<int>(fleet.robots.size());
  config.min_robots = config.expected_robots;
  config.eps = options.eps;
  config.min_pts = options.min_pts;
  config.embedding_dim = fleet.embedding_dim;
  config.log_level = "warning";
  return config;
}

StatusOr<std::unique_ptr<FederationLink>> MakeLink(const Fleet& fleet,
                                                   const ExperimentOptions& options,
                                                   const std::string& state_dir,
                                                   bool single_cluster) {
  server::ServerConfig config = ServerConfigFor(fleet, options, state_dir);
  if (options.transport == "tcp") {
    // fedec-server has no FedAvg switch (FedEcOptions::single_cluster is no config key):
    // an eps above every distance puts every robot in one cluster, which is FedAvg.
    if (single_cluster) config.eps = kFedAvgEps;
    std::vector<std::string> ids;
    for (const RobotData* r : fleet.robots) ids.push_back(r->member.id);
    for (const RobotData* r : fleet.joiners) ids.push_back(r->member.id);
    TcpLinkOptions tcp{options.server_binary, options.upload_mbps, ids};
    return MakeTcpLink(config, tcp);
  }
  ASSIGN_OR_RETURN(server::FederationOptions fed, server::FederationOptionsFor(config));
  fed.fed_ec.single_cluster = single_cluster;
  return MakeInprocLink(std::move(fed), state_dir);
}

}  // namespace

ModeOutcome FromFederated(std::string name, const FederatedResult& fl, int local_epochs) {
  ModeOutcome m;
  m.name = std::move(name);
  m.epochs_per_round = local_epochs;
  m.epochs_total = local_epochs * static_cast<int>(fl.val_loss.size());
  m.val_loss = fl.val_loss;
  m.upload_bytes = fl.upload_bytes;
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
  ASSIGN_OR_RETURN(std::unique_ptr<FederationLink> link,
                   MakeLink(fleet, options, state_dir, run.single_cluster));
  FederatedOptions fo;
  fo.rounds = run.rounds;
  fo.local_epochs = run.local_epochs;
  fo.stop_at_loss = run.stop_at_loss;
  // "NAME@DENSITY" sweeps a top-k codec at another density than --topk-density.
  ASSIGN_OR_RETURN(fo.codec, robot::ParseUpdateCodec(run.codec, options.topk_density));
  fo.train = options.train;
  fo.init_seed = options.seed;
  fo.progress = Prefixed(options.progress, tag);
  StatusOr<FederatedResult> result =
      RunFederated(fleet.robots, run.joins ? fleet.joiners : std::vector<const RobotData*>{},
                   fleet.preset, link.get(), fo);
  link.reset();
  std::filesystem::remove_all(state_dir, ignored);
  if (!result.ok()) return result.status().WithContext("run " + tag);
  return result;
}

}  // namespace fedec::experiment
