// RobotDaemon: the round loop, the upload of pending updates and the join path.
#include <variant>

#include "common/base/shutdown.h"
#include "fmt/format.h"
#include "robot/robot_daemon.h"
#include "robot/update_encoder.h"
#include "proto_bin/upload.h"

namespace fedec::robot {

Status RobotDaemon::PrepareUpload() {
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, OpenData());
  ASSIGN_OR_RETURN(int64_t train_samples, TrainLocally(*dataset, config_.local_epochs));
  ASSIGN_OR_RETURN(std::vector<float> embedding, embed::MeanEmbedding(*dataset, *embedder_));
  UpdateCodecOptions codec{config_.codec, config_.topk_density};
  PendingUpload pending;
  pending.round = state_.last_closed_round + 1;
  pending.num_samples = train_samples;
  pending.embedding = std::move(embedding);
  ASSIGN_OR_RETURN(pending.blob, EncodeUpdate(model_->ToModelState(), state_.base,
                                              state_.base_round, codec, &state_.residual));
  state_.pending = std::move(pending);
  // Durable before the first byte leaves: a restart resumes this very upload.
  return Save();
}

Status RobotDaemon::UploadPending() {
  PendingUpload& pending = *state_.pending;
  base::Logger log = log_.With("round", pending.round);
  ASSIGN_OR_RETURN(proto::ClientSession session, ConnectPatiently());
  const uint32_t chunk = static_cast<uint32_t>(config_.chunk_kib) * 1024;
  proto::UploadBegin begin =
      proto::MakeUploadBegin(static_cast<uint64_t>(pending.round), config_.id,
                             static_cast<uint64_t>(pending.num_samples), pending.embedding,
                             pending.blob, chunk);
  const auto start = std::chrono::steady_clock::now();
  StatusOr<proto::UploadResult> report = proto::SendUpload(
      session, begin, pending.blob, [this](uint64_t, uint64_t) { notifier_->MaybePingWatchdog(); });
  // SendUpload reports STALE_ROUND as FAILED_PRECONDITION, REJECTED_UPDATE as
  // INVALID_ARGUMENT.
  const bool stale = report.status().code() == StatusCode::kFailedPrecondition;
  const bool refused = report.status().code() == StatusCode::kInvalidArgument;
  if (stale || refused) {
    // The round closed without us, or the server refused the update: drop it and
    // resynchronise (a refused delta goes out as a full model next time).
    log.Warning("update dropped: {}", report.status().message());
    if (refused) {
      state_.base.reset();
      state_.base_round = 0;
    }
    state_.pending.reset();
    RETURN_IF_ERROR(Save());
    // A refusal repeats until something changes (a config, a model): back off first.
    if (refused) return report.status();
    return OkStatus();
  }
  RETURN_IF_ERROR(report.status());
  retry_.OnAccepted();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double mbps = seconds > 0 ? report->sent_bytes * 8 / seconds / 1e6 : 0;
  log.Info("uploaded {} bytes in {:.2f} s ({:.2f} Mbit/s){}", pending.blob.size(), seconds,
           mbps,
           report->resumed_from_bytes > 0
               ? fmt::format(", resumed at byte {}", report->resumed_from_bytes)
               : std::string());
  notifier_->SetStatus(fmt::format("round {}: uploaded, waiting for the cluster model",
                                   pending.round));
  ASSIGN_OR_RETURN(proto::ModelMsg model, RequestModel(session, pending.round - 1));
  const bool participated = static_cast<int64_t>(model.round) == pending.round;
  state_.pending.reset();
  RETURN_IF_ERROR(Install(model, participated));
  state_.rounds_done += 1;
  RETURN_IF_ERROR(Save());
  EvaluateAndLog(model.cluster_id == proto::kNoiseCluster ? "local model" : "cluster model");
  return OkStatus();
}

Status RobotDaemon::RunRound() {
  if (!state_.pending) {
    ASSIGN_OR_RETURN(proto::ClientSession session, ConnectPatiently());
    ASSIGN_OR_RETURN(proto::ModelMsg latest, RequestModel(session, state_.last_closed_round));
    session.Close();
    RETURN_IF_ERROR(Install(latest, /*participated=*/false));
    RETURN_IF_ERROR(PrepareUpload());
  }
  return UploadPending();
}

Status RobotDaemon::RunJoin() {
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, OpenData());
  ASSIGN_OR_RETURN(std::vector<float> embedding, embed::MeanEmbedding(*dataset, *embedder_));
  while (!base::ShutdownRequested()) {
    ASSIGN_OR_RETURN(proto::ClientSession session, ConnectPatiently());
    RETURN_IF_ERROR(session.Send(proto::Join{dataset->size(), embedding}));
    ASSIGN_OR_RETURN(proto::Message reply, session.Receive());
    if (auto* model = std::get_if<proto::ModelMsg>(&reply)) {
      RETURN_IF_ERROR(Install(*model, /*participated=*/false));
      log_.Info("joined: {}", model->cluster_id == proto::kNoiseCluster
                                  ? std::string("no cluster near, keeping the initial model")
                                  : fmt::format("cluster {}", model->cluster_id));
      RETURN_IF_ERROR(Save());
      EvaluateAndLog(model->cluster_id == proto::kNoiseCluster ? "no cluster: initial model"
                                                               : "joined cluster model");
      return OkStatus();
    }
    Status error = std::holds_alternative<proto::Error>(reply)
                       ? ServerError(std::get<proto::Error>(reply))
                       : UnavailableError("unexpected reply to JOIN");
    if (error.code() != StatusCode::kNotFound) return error;
    log_.Info("no cluster exists yet; asking again later");
    Wait(retry_.NextDelay(Failure::kUnreachable));
  }
  return OkStatus();
}

Status RobotDaemon::Run(base::ServiceNotifier* notifier) {
  notifier_ = notifier;
  notifier->Ready(fmt::format("robot {}: {} rounds done", config_.id, state_.rounds_done));
  if (config_.join) return RunJoin();
  while (!base::ShutdownRequested()) {
    if (config_.rounds > 0 && state_.rounds_done >= config_.rounds) {
      log_.Info("{} rounds done; stopping", state_.rounds_done);
      break;
    }
    Status s = RunRound();
    if (s.code() == StatusCode::kCancelled) break;
    if (s.code() == StatusCode::kUnauthenticated || s.code() == StatusCode::kDataLoss ||
        s.code() == StatusCode::kFailedPrecondition) {
      return s;  // A refused key, a corrupt state or a version skew: retrying cannot help.
    }
    if (!s.ok()) {
      // UploadPending returns REJECTED_UPDATE as INVALID_ARGUMENT (the update is dropped).
      const Failure failure =
          s.code() == StatusCode::kInvalidArgument ? Failure::kRefused : Failure::kUnreachable;
      std::chrono::nanoseconds delay = retry_.NextDelay(failure);
      log_.Warning("{} ({}); next attempt in {:.1f} s",
                   failure == Failure::kRefused
                       ? fmt::format("update refused, {} in a row", retry_.refusals_in_a_row())
                       : std::string("round failed"),
                   s.ToString(), std::chrono::duration<double>(delay).count());
      Wait(delay);
    }
  }
  notifier->Stopping("stopping");
  return OkStatus();
}

}  // namespace fedec::robot
