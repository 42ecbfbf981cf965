#include "robot/robot_daemon.h"

#include <cmath>
#include <variant>

#include "common/base/net_address.h"
#include "common/base/shutdown.h"
#include "common/data/split.h"
#include "common/models/trainer.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "robot/update_encoder.h"

namespace fedec::robot {
namespace {

constexpr uint64_t kSplitSeed = 7;  // The validation split is the robot's own, and stable.

std::chrono::milliseconds Ms(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(std::llround(seconds * 1000)));
}

}  // namespace

RobotDaemon::RobotDaemon(RobotConfig config, base::Clock* clock)
    : config_(std::move(config)), clock_(clock),
      log_(base::Logger().With("robot", config_.id)),
      retry_(std::random_device{}(),
             std::chrono::duration_cast<std::chrono::nanoseconds>(
                 std::chrono::duration<double>(config_.refused_retry_initial_s))) {}

StatusOr<std::unique_ptr<RobotDaemon>> RobotDaemon::Start(const RobotConfig& config,
                                                          base::Clock* clock) {
  std::unique_ptr<RobotDaemon> d(new RobotDaemon(config, clock));
  ASSIGN_OR_RETURN(d->key_, proto::ReadRobotKeyFile(config.key_file));
  if (d->key_.robot_id != config.id) {
    return InvalidArgumentError(fmt::format("key file {} is robot {}'s, not {}'s",
                                            config.key_file, d->key_.robot_id, config.id));
  }
  ASSIGN_OR_RETURN(d->preset_, models::FindPreset(config.model));
  // Every robot starts from the same initial model: FedAvg needs a common starting point.
  ASSIGN_OR_RETURN(d->model_, models::MakeModel(config.model, config.init_seed));
  ASSIGN_OR_RETURN(d->embedder_, embed::MakeEmbedder(config.embedder));
  ASSIGN_OR_RETURN(d->state_, LoadRobotState(config.state_dir));
  if (d->state_.model) {
    RETURN_IF_ERROR(d->model_->LoadModelState(*d->state_.model)
                        .WithContext("loading the saved model of " + config.state_dir));
  }
  d->log_.Info("started: model {}, embedder {}, {} rounds done, last closed round {}{}",
               config.model, config.embedder, d->state_.rounds_done,
               d->state_.last_closed_round,
               d->state_.pending ? fmt::format(", update for round {} pending",
                                               d->state_.pending->round)
                                 : std::string());
  return d;
}

Status RobotDaemon::Save() {
  state_.model = model_->ToModelState();
  return SaveRobotState(config_.state_dir, state_);
}

StatusOr<std::unique_ptr<data::Dataset>> RobotDaemon::OpenData() const {
  return data::Dataset::Open(config_.data);
}

StatusOr<proto::ClientSession> RobotDaemon::Connect() {
  ASSIGN_OR_RETURN(base::HostPort server, base::ParseHostPort(config_.server));
  proto::SessionOptions options;
  options.send_rate_bits_per_s = config_.upload_mbps * 1e6;
  options.io_timeout = Ms(config_.io_timeout_s);
  options.clock = clock_;
  return proto::ClientSession::Connect(server, config_.id, key_.key, options);
}

StatusOr<proto::ClientSession> RobotDaemon::ConnectPatiently() {
  while (!base::ShutdownRequested()) {
    StatusOr<proto::ClientSession> session = Connect();
    if (session.ok()) {
      retry_.OnConnected();
      return session;
    }
    if (session.status().code() == StatusCode::kUnauthenticated ||
        session.status().code() == StatusCode::kFailedPrecondition) {
      return session.status();  // Retrying with the same key or version cannot help.
    }
    std::chrono::nanoseconds delay = retry_.NextDelay(Failure::kUnreachable);
    log_.Warning("server unreachable ({}); training locally, retrying in {:.1f} s",
                 session.status().message(), std::chrono::duration<double>(delay).count());
    if (!config_.join) {
      ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, OpenData());
      RETURN_IF_ERROR(TrainLocally(*dataset, 1).status());
    }
    notifier_->MaybePingWatchdog();
    Wait(delay);
  }
  return CancelledError("shutting down");
}

StatusOr<proto::ModelMsg> RobotDaemon::RequestModel(proto::ClientSession& session,
                                                    int64_t have_round) {
  RETURN_IF_ERROR(session.Send(proto::ModelRequest{static_cast<uint64_t>(have_round)}));
  while (!base::ShutdownRequested()) {
    ASSIGN_OR_RETURN(proto::Message message, session.Receive());
    if (auto* model = std::get_if<proto::ModelMsg>(&message)) return std::move(*model);
    if (auto* error = std::get_if<proto::Error>(&message)) return ServerError(*error);
    notifier_->MaybePingWatchdog();  // Heartbeats while the round is still open.
  }
  return CancelledError("shutting down");
}

Status RobotDaemon::Install(const proto::ModelMsg& msg, bool participated) {
  state_.last_closed_round = std::max<int64_t>(state_.last_closed_round, msg.round);
  if (msg.cluster_id == proto::kNoiseCluster || msg.blob.empty()) {
    if (participated) log_.With("round", msg.round).Info("noise: keeping the local model");
    return OkStatus();
  }
  ASSIGN_OR_RETURN(proto::Blob blob, proto::DecodeBlob(msg.blob));
  RETURN_IF_ERROR(model_->LoadModelState(blob.state).WithContext("installing a cluster model"));
  // Only models of rounds this robot took part in are delta bases the server can find.
  if (participated) {
    state_.base = std::move(blob.state);
    state_.base_round = static_cast<int64_t>(msg.round);
  } else {
    state_.base.reset();
    state_.base_round = 0;
  }
  log_.With("round", msg.round).Info("installed the model of cluster {}", msg.cluster_id);
  return OkStatus();
}

Status RobotDaemon::ServerError(const proto::Error& error) {
  return proto::ErrorCodeToStatus(
      error.code, fmt::format("server: {}: {}", proto::ErrorCodeName(error.code), error.text));
}

StatusOr<int64_t> RobotDaemon::TrainLocally(const data::Dataset& dataset, int epochs) {
  data::SplitIndices split = data::SplitDataset(dataset, config_.val_fraction, kSplitSeed);
  data::SubsetSource train(&dataset, split.train);
  models::TrainOptions options;
  options.epochs = epochs;
  options.batch_size = config_.batch;
  options.learning_rate = static_cast<float>(config_.learning_rate);
  options.validation_fraction = 0;
  options.seed = static_cast<uint64_t>(state_.rounds_done) * 1000 + kSplitSeed;
  options.progress_every_steps = 20;
  options.progress = [this](const std::string&) { notifier_->MaybePingWatchdog(); };
  models::Trainer trainer(model_.get(), preset_, options);
  ASSIGN_OR_RETURN(models::TrainReport report, trainer.Train(train));
  const models::EpochReport& last = report.epochs.back();
  log_.With("round", state_.last_closed_round + 1)
      .Info("trained {} epochs on {} samples: train loss {:.5f} ({:.1f} s/epoch)", epochs,
            report.train_samples, last.train_loss, last.seconds);
  return static_cast<int64_t>(split.train.size());
}

void RobotDaemon::Wait(std::chrono::nanoseconds delay) {
  Pause(
      clock_, delay, [this] { notifier_->MaybePingWatchdog(); },
      [] { return base::ShutdownRequested(); });
}

void RobotDaemon::EvaluateAndLog(const std::string& what) {
  StatusOr<std::unique_ptr<data::Dataset>> dataset = OpenData();
  if (!dataset.ok()) return;
  data::SplitIndices split = data::SplitDataset(**dataset, config_.val_fraction, kSplitSeed);
  models::Trainer trainer(model_.get(), preset_, models::TrainOptions{});
  StatusOr<double> loss = trainer.Evaluate(**dataset, split.validation);
  if (loss.ok()) {
    log_.With("round", state_.last_closed_round).Info("{}: validation loss {:.5f} on {} samples",
                                                      what, *loss, split.validation.size());
  }
}

}  // namespace fedec::robot
