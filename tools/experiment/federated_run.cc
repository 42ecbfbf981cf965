#include "tools/experiment/federated_run.h"

#include <chrono>
#include <memory>

#include "common/base/stats.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/upload.h"

namespace fedec::experiment {
namespace {

// What a robot keeps between rounds (robot_state.h's model, base and residual).
struct SimRobot {
  tensor::ModelState model;
  std::optional<tensor::ModelState> base;
  int64_t base_round = 0;
  std::optional<tensor::ModelState> residual;
};

class Federated {
 public:
  Federated(const std::vector<const RobotData*>& robots, const models::PresetInfo& preset,
            FederationLink* link, const FederatedOptions& options)
      : robots_(robots), preset_(preset), link_(link), options_(options) {}

  Status Init(FederatedResult* result) {
    ASSIGN_OR_RETURN(model_, models::MakeModel(preset_.name, options_.init_seed));
    initial_ = model_->ToModelState();
    sims_.assign(robots_.size(), SimRobot{initial_, std::nullopt, 0, std::nullopt});
    result->upload_bytes.assign(robots_.size(), 0);
    result->download_bytes.assign(robots_.size(), 0);
    result->first_round_bytes.assign(robots_.size(), 0);
    result->clusters.assign(robots_.size(), proto::kNoiseCluster);
    return OkStatus();
  }

  // Steps 1-3 for robot i in `round`.
  Status TrainAndUpload(size_t i, int64_t round, FederatedResult* result) {
    const RobotData& r = *robots_[i];
    SimRobot& sim = sims_[i];
    RETURN_IF_ERROR(model_->LoadModelState(sim.model));
    const auto train_start = std::chrono::steady_clock::now();
    RETURN_IF_ERROR(TrainEpochs(model_.get(), preset_, *r.train, options_.local_epochs,
                                RobotRoundSeed(round - 1), options_.train)
                        .status()
                        .WithContext(fmt::format("training {} in round {}", r.member.id, round)));
    sim.model = model_->ToModelState();
    const auto upload_start = std::chrono::steady_clock::now();
    train_s_ += std::chrono::duration<double>(upload_start - train_start).count();
    ASSIGN_OR_RETURN(std::string blob, robot::EncodeUpdate(sim.model, sim.base, sim.base_round,
                                                           options_.codec, &sim.residual));
    proto::UploadBegin begin =
        proto::MakeUploadBegin(static_cast<uint64_t>(round), r.member.id, r.train_rows.size(),
                               r.embedding, blob, kUploadChunkBytes);
    StatusOr<uint64_t> sent = link_->Upload(begin, blob);
    if (!sent.ok()) {
      return sent.status().WithContext(
          fmt::format("uploading {}'s update of round {}", r.member.id, round));
    }
    upload_s_ += base::SecondsSince(upload_start);
    result->upload_bytes[i] += *sent;
    if (round == 1) result->first_round_bytes[i] = *sent;
    return OkStatus();
  }

  // Steps 4-5 for robot i: returns its validation loss.
  StatusOr<double> InstallAndScore(size_t i, int64_t round, FederatedResult* result) {
    const RobotData& r = *robots_[i];
    SimRobot& sim = sims_[i];
    ASSIGN_OR_RETURN(proto::ModelMsg msg,
                     link_->FetchModel(r.member.id, static_cast<uint64_t>(round - 1)));
    if (static_cast<int64_t>(msg.round) != round) {
      return InternalError(
          fmt::format("{} asked for round {} and got round {}", r.member.id, round, msg.round));
    }
    result->clusters[i] = msg.cluster_id;
    result->download_bytes[i] += msg.blob.size();
    if (msg.cluster_id != proto::kNoiseCluster && !msg.blob.empty()) {
      ASSIGN_OR_RETURN(proto::Blob blob, proto::DecodeBlob(msg.blob));
      sim.model = blob.state;
      sim.base = std::move(blob.state);
      sim.base_round = round;
    }
    RETURN_IF_ERROR(model_->LoadModelState(sim.model));
    return ValidationLoss(model_.get(), preset_, r);
  }

  Status RunRound(int64_t round, FederatedResult* result) {
    const auto start = std::chrono::steady_clock::now();
    train_s_ = upload_s_ = 0;
    for (size_t i = 0; i < robots_.size(); ++i) RETURN_IF_ERROR(TrainAndUpload(i, round, result));
    std::vector<double> losses;
    for (size_t i = 0; i < robots_.size(); ++i) {
      ASSIGN_OR_RETURN(double loss, InstallAndScore(i, round, result));
      losses.push_back(loss);
    }
    result->val_loss.push_back(losses);
    if (options_.progress) {
      const double total = base::SecondsSince(start);
      options_.progress(
          fmt::format("round {}/{}: average validation loss {:.5f} ({:.1f} s: training {:.1f} s, "
                      "encoding + upload {:.1f} s, aggregation + scoring {:.1f} s)",
                      round, options_.rounds, base::Mean(losses), total, train_s_, upload_s_,
                      total - train_s_ - upload_s_));
    }
    return OkStatus();
  }

  Status JoinAll(const std::vector<const RobotData*>& joiners, FederatedResult* result) {
    for (const RobotData* j : joiners) {
      proto::Join join{j->train_rows.size() + j->validation_rows.size(), j->embedding};
      ASSIGN_OR_RETURN(proto::ModelMsg msg, link_->Join(j->member.id, join));
      result->join_clusters.push_back(msg.cluster_id);
      if (msg.cluster_id == proto::kNoiseCluster || msg.blob.empty()) {
        result->join_models.push_back(std::nullopt);
        continue;
      }
      ASSIGN_OR_RETURN(proto::Blob blob, proto::DecodeBlob(msg.blob));
      result->join_models.push_back(std::move(blob.state));
    }
    return OkStatus();
  }

  void Finish(FederatedResult* result) {
    for (SimRobot& sim : sims_) result->models.push_back(std::move(sim.model));
  }

 private:
  const std::vector<const RobotData*>& robots_;
  const models::PresetInfo& preset_;
  FederationLink* link_;
  const FederatedOptions& options_;
  std::unique_ptr<models::Model> model_;  // One network, loaded with each robot's state.
  tensor::ModelState initial_;
  std::vector<SimRobot> sims_;
  double train_s_ = 0, upload_s_ = 0;  // This round's, for the progress line.
};

}  // namespace

StatusOr<FederatedResult> RunFederated(const std::vector<const RobotData*>& robots,
                                       const std::vector<const RobotData*>& joiners,
                                       const models::PresetInfo& preset, FederationLink* link,
                                       const FederatedOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  FederatedResult result;
  Federated run(robots, preset, link, options);
  RETURN_IF_ERROR(run.Init(&result));
  for (int64_t round = 1; round <= options.rounds; ++round) {
    RETURN_IF_ERROR(run.RunRound(round, &result));
    if (options.stop_at_loss && base::Mean(result.val_loss.back()) <= *options.stop_at_loss) break;
  }
  RETURN_IF_ERROR(run.JoinAll(joiners, &result));
  run.Finish(&result);
  result.seconds = base::SecondsSince(start);
  return result;
}

}  // namespace fedec::experiment
