// RunExperiment: loading the fleet, the four modes, the clustering and the transfer.
// The sweeps (E and codecs) are in experiment_sweeps.cc.
#include "tools/experiment/experiment.h"

#include <chrono>
#include <filesystem>
#include <system_error>

#include "common/fl/adjusted_rand_index.h"
#include "common/fl/ipr.h"
#include "fmt/format.h"
#include "proto_bin/blob_file.h"
#include "server/fed_ec_round.h"
#include "server/server_config.h"
#include "server/server_daemon.h"
#include "tools/experiment/baseline_runs.h"
#include "tools/experiment/experiment_internal.h"
#include "tools/experiment/mode_checkpoint.h"
#include "tools/experiment/pca.h"

namespace fedec::experiment {
namespace {

ModeOutcome FromBaseline(std::string name, const BaselineResult& b, int epochs) {
  ModeOutcome m;
  m.name = std::move(name);
  m.epochs_per_round = 1;
  m.epochs_total = epochs;
  m.val_loss = b.val_loss;
  m.upload_bytes.assign(b.val_loss.front().size(), 0);
  m.seconds = b.seconds;
  return m;
}

StatusOr<double> Ipr(const ModeOutcome& fl, const ModeOutcome& local) {
  std::vector<fl::RobotLosses> losses;
  for (size_t i = 0; i < fl.final_loss().size(); ++i) {
    losses.push_back({fl.final_loss()[i], local.final_loss()[i]});
  }
  return fl::IncentivizedParticipationRate(losses);
}

Status Cluster(const Fleet& fleet, ExperimentResult* result) {
  std::vector<int> truth, found;
  for (size_t i = 0; i < fleet.robots.size(); ++i) {
    truth.push_back(fleet.robots[i]->environment);
    found.push_back(result->fedec.clusters[i]);
  }
  ASSIGN_OR_RETURN(result->ari, fl::AdjustedRandIndex(truth, found));
  std::vector<std::vector<float>> fit, joiners;
  for (const RobotData* r : fleet.robots) fit.push_back(r->embedding);
  for (const RobotData* r : fleet.joiners) joiners.push_back(r->embedding);
  ASSIGN_OR_RETURN(Projection2d robots, Pca2d(fit, fit));
  result->robot_projection = robots.points;
  result->explained_variance = robots.explained_variance_ratio;
  if (!joiners.empty()) {
    ASSIGN_OR_RETURN(Projection2d j, Pca2d(fit, joiners));
    result->joiner_projection = j.points;
  }
  return OkStatus();
}

// Saves `state` as OUT/models/<mode>/<name>.blob (fp32, the proto_bin blob file format).
Status SaveModel(const std::string& out_dir, const std::string& mode, const std::string& name,
                 const tensor::ModelState& state, ExperimentResult* result) {
  const std::string rel = fmt::format("models/{}/{}.blob", mode, name);
  const std::string path = out_dir + "/" + rel;
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), error);
  if (error) return InternalError(fmt::format("creating {}: {}", path, error.message()));
  RETURN_IF_ERROR(proto::WriteBlobFile(path, state));
  result->model_files.push_back({mode, name, rel});
  return OkStatus();
}

Status SaveModels(const Fleet& fleet, const ModelSet& models, ExperimentResult* result) {
  const std::string& out = result->options.out_dir;
  for (size_t i = 0; i < fleet.robots.size(); ++i) {
    const std::string& id = fleet.robots[i]->member.id;
    RETURN_IF_ERROR(SaveModel(out, "local", id, models.local[i], result));
    RETURN_IF_ERROR(SaveModel(out, "fedavg", id, models.fedavg[i], result));
    RETURN_IF_ERROR(SaveModel(out, "fedec", id, models.fedec[i], result));
  }
  RETURN_IF_ERROR(SaveModel(out, "central", "central", models.central, result));
  for (size_t j = 0; j < fleet.joiners.size(); ++j) {
    const std::string& id = fleet.joiners[j]->member.id;
    RETURN_IF_ERROR(SaveModel(out, "local", id, models.join_local[j], result));
    if (models.join_fedavg[j]) {
      RETURN_IF_ERROR(SaveModel(out, "fedavg", id, *models.join_fedavg[j], result));
    }
    if (models.join_fedec[j]) {
      RETURN_IF_ERROR(SaveModel(out, "fedec", id, *models.join_fedec[j], result));
    }
  }
  return OkStatus();
}

ModeCheckpoint BaselineCheckpoint(std::string name, BaselineResult b, int epochs) {
  ModeCheckpoint c;
  c.outcome = FromBaseline(std::move(name), b, epochs);
  c.models = std::move(b.models);
  return c;
}

// Local and Central, each from its checkpoint when resuming.
Status RunBaselines(const Fleet& fleet, ExperimentResult* result, ModelSet* models) {
  const ExperimentOptions& o = result->options;
  auto train_local = [&]() -> StatusOr<ModeCheckpoint> {
    BaselineOptions b{o.rounds, o.train, o.seed, Prefixed(o.progress, "local")};
    ASSIGN_OR_RETURN(BaselineResult run, RunLocal(fleet.robots, fleet.preset, b));
    return BaselineCheckpoint("local", std::move(run), o.rounds);
  };
  auto train_central = [&]() -> StatusOr<ModeCheckpoint> {
    BaselineOptions b{o.rounds, o.train, o.seed, Prefixed(o.progress, "central")};
    ASSIGN_OR_RETURN(BaselineResult run, RunCentral(fleet.robots, fleet.preset, b));
    ModeCheckpoint c = BaselineCheckpoint("central", std::move(run), o.rounds);
    for (size_t i = 0; i < fleet.robots.size(); ++i) {
      c.outcome.upload_bytes[i] = fleet.robots[i]->dataset_bytes;  // The raw data.
    }
    return c;
  };
  ASSIGN_OR_RETURN(ModeCheckpoint local, CheckpointedMode(o, "local", train_local));
  result->local = std::move(local.outcome);
  models->local = std::move(local.models);
  ASSIGN_OR_RETURN(ModeCheckpoint central, CheckpointedMode(o, "central", train_central));
  result->central = std::move(central.outcome);
  models->central = std::move(central.models.front());
  return OkStatus();
}

Status RunModes(const Fleet& fleet, ExperimentResult* result, ModelSet* models) {
  const ExperimentOptions& o = result->options;
  RETURN_IF_ERROR(RunBaselines(fleet, result, models));
  for (bool fedavg : {true, false}) {
    const std::string name = fedavg ? "fedavg" : "fedec";
    auto train = [&]() -> StatusOr<ModeCheckpoint> {
      FlRun run{name, fedavg, o.local_epochs, o.rounds, o.codec, /*joins=*/true, std::nullopt};
      ASSIGN_OR_RETURN(FederatedResult fl, RunFlMode(fleet, o, run));
      return ModeCheckpoint{FromFederated(name, fl, o.local_epochs), std::move(fl.models),
                            std::move(fl.join_models), fl.join_clusters};
    };
    ASSIGN_OR_RETURN(ModeCheckpoint c, CheckpointedMode(o, name, train));
    (fedavg ? result->fedavg : result->fedec) = std::move(c.outcome);
    (fedavg ? models->fedavg : models->fedec) = std::move(c.models);
    (fedavg ? models->join_fedavg : models->join_fedec) = std::move(c.join_models);
    if (!fedavg) models->join_clusters = c.join_clusters;
  }
  ASSIGN_OR_RETURN(result->fedavg_ipr, Ipr(result->fedavg, result->local));
  ASSIGN_OR_RETURN(result->fedec_ipr, Ipr(result->fedec, result->local));
  return OkStatus();
}

StatusOr<double> LossOf(const Fleet& fleet, const tensor::ModelState& state,
                        const RobotData& robot) {
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(fleet.preset.name));
  RETURN_IF_ERROR(model->LoadModelState(state));
  return ValidationLoss(model.get(), fleet.preset, robot);
}

// The JOIN decisions of the joiners against the Fed-EC clustering of the training robots
// (their embeddings do not change between rounds, so this is the last round's).
StatusOr<std::vector<server::JoinDecision>> JoinDecisions(const Fleet& fleet,
                                                          const ExperimentOptions& o) {
  server::ServerConfig config;
  config.model = o.model;
  config.eps = o.eps;
  config.min_pts = o.min_pts;
  config.embedding_dim = fleet.embedding_dim;
  ASSIGN_OR_RETURN(server::FederationOptions options, server::FederationOptionsFor(config));
  std::vector<server::RobotRoundInput> inputs;
  for (const RobotData* r : fleet.robots) {
    inputs.push_back({r->member.id, r->embedding, static_cast<int64_t>(r->train_rows.size())});
  }
  std::vector<Status> rejections;
  ASSIGN_OR_RETURN(server::RoundClustering clustering,
                   server::ClusterRobots(inputs, options.fed_ec, &rejections));
  std::vector<server::JoinDecision> decisions;
  for (const RobotData* j : fleet.joiners) {
    ASSIGN_OR_RETURN(server::JoinDecision d, server::DecideJoin(clustering, j->embedding));
    decisions.push_back(d);
  }
  return decisions;
}

Status RunTransfer(const Fleet& fleet, ExperimentResult* result, ModelSet* models) {
  if (fleet.joiners.empty()) return OkStatus();
  const ExperimentOptions& o = result->options;
  auto train_local = [&]() -> StatusOr<ModeCheckpoint> {
    BaselineOptions b{o.rounds, o.train, o.seed, Prefixed(o.progress, "join local-only")};
    ASSIGN_OR_RETURN(BaselineResult run, RunLocal(fleet.joiners, fleet.preset, b));
    return BaselineCheckpoint("join-local", std::move(run), o.rounds);
  };
  ASSIGN_OR_RETURN(ModeCheckpoint local, CheckpointedMode(o, "join-local", train_local));
  models->join_local = std::move(local.models);
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> initial,
                   models::MakeModel(fleet.preset.name, o.seed));
  const tensor::ModelState initial_state = initial->ToModelState();
  ASSIGN_OR_RETURN(std::vector<server::JoinDecision> decisions, JoinDecisions(fleet, o));
  for (size_t j = 0; j < fleet.joiners.size(); ++j) {
    const RobotData& r = *fleet.joiners[j];
    TransferOutcome t;
    t.nearest_distance = decisions[j].nearest_distance;
    t.nearest_core_distance = decisions[j].nearest_core_distance;
    t.eps = decisions[j].eps;
    t.join_radius = decisions[j].join_radius;
    t.within_eps = decisions[j].within_eps;
    t.id = r.member.id;
    t.environment = r.member.environment;
    t.cluster = models->join_clusters[j];
    t.local_only_loss = local.outcome.final_loss()[j];
    ASSIGN_OR_RETURN(t.initial_model_loss, LossOf(fleet, initial_state, r));
    ASSIGN_OR_RETURN(t.cluster_model_loss,
                     LossOf(fleet, models->join_fedec[j].value_or(initial_state), r));
    ASSIGN_OR_RETURN(t.fedavg_model_loss,
                     LossOf(fleet, models->join_fedavg[j].value_or(initial_state), r));
    result->transfer.push_back(t);
  }
  return OkStatus();
}

}  // namespace

double ModeOutcome::AverageFinalLoss() const {
  double sum = 0;
  for (double x : final_loss()) sum += x;
  return sum / static_cast<double>(final_loss().size());
}

std::vector<double> ModeOutcome::AverageByRound() const {
  std::vector<double> avg;
  for (const auto& round : val_loss) {
    double sum = 0;
    for (double x : round) sum += x;
    avg.push_back(sum / static_cast<double>(round.size()));
  }
  return avg;
}

std::optional<int> RoundsToTarget(const std::vector<double>& average_by_round, double target) {
  for (size_t i = 0; i < average_by_round.size(); ++i) {
    if (average_by_round[i] <= target) return static_cast<int>(i) + 1;
  }
  return std::nullopt;
}

StatusOr<ExperimentResult> RunClusteringReport(const ExperimentOptions& options) {
  ExperimentResult result;
  result.options = options;
  ASSIGN_OR_RETURN(Fleet fleet, LoadFleet(options, &result));
  RETURN_IF_ERROR(CompareEpsRules(fleet, &result).WithContext("comparing the eps rules"));
  return result;
}

StatusOr<ExperimentResult> RunExperiment(const ExperimentOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ExperimentResult result;
  result.options = options;
  ASSIGN_OR_RETURN(Fleet fleet, LoadFleet(options, &result));
  RETURN_IF_ERROR(CompareEpsRules(fleet, &result).WithContext("comparing the eps rules"));
  ASSIGN_OR_RETURN(result.untrained_loss, UntrainedLoss(fleet, options));
  ModelSet models;
  RETURN_IF_ERROR(RunModes(fleet, &result, &models).WithContext("training the four modes"));
  RETURN_IF_ERROR(RunExtraModes(fleet, &result).WithContext("the clustered-FL methods"));
  RETURN_IF_ERROR(Cluster(fleet, &result).WithContext("scoring the clusters"));
  RETURN_IF_ERROR(RunTransfer(fleet, &result, &models).WithContext("transfer to new robots"));
  RETURN_IF_ERROR(SaveModels(fleet, models, &result).WithContext("saving the models"));
  RETURN_IF_ERROR(RunEpochSweep(fleet, &result).WithContext("the local-epochs sweep"));
  RETURN_IF_ERROR(RunCodecSweep(fleet, &result).WithContext("the codec sweep"));
  std::error_code ignored;
  std::filesystem::remove_all(WorkDir(options), ignored);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fedec::experiment
