#include "tools/experiment/clustered_fl_run.h"

#include <chrono>
#include <memory>
#include <optional>

#include "common/base/stats.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"
#include "robot/update_encoder.h"
#include "server/cluster_aggregator.h"
#include "tools/experiment/cfl_partition.h"

namespace fedec::experiment {
namespace {

// What a robot keeps between rounds (robot_state.h's base and residual).
struct ClusteredSimRobot {
  std::optional<tensor::ModelState> base;  // The model it trained from last (nullopt: none).
  int64_t base_round = 0;
  std::optional<tensor::ModelState> residual;
};

// The server's cluster-model encoding (server/federation_round.cc ClusterModelEncoding).
proto::BlobEncodeOptions DownloadEncoding() {
  proto::BlobEncodeOptions options;
  options.codec = proto::TensorCodec::kFp32;
  options.zlib_level = 1;
  return options;
}

class ClusteredRun {
 public:
  ClusteredRun(const std::vector<const RobotData*>& robots, const models::PresetInfo& preset,
               const ClusteredFlOptions& options)
      : robots_(robots), preset_(preset), o_(options), fo_(options.fl) {}

  Status Init(FederatedResult* result) {
    if (o_.method != "ifca" && o_.method != "cfl") {
      return InvalidArgumentError(fmt::format("clustered FL method '{}': ifca or cfl", o_.method));
    }
    if (o_.method == "ifca" && o_.ifca_models < 1) {
      return InvalidArgumentError(fmt::format("IFCA with k = {} models", o_.ifca_models));
    }
    ASSIGN_OR_RETURN(model_, models::MakeModel(preset_.name, fo_.init_seed));
    models_.push_back(model_->ToModelState());
    if (o_.method == "ifca") {
      for (int c = 1; c < o_.ifca_models; ++c) {
        ASSIGN_OR_RETURN(std::unique_ptr<models::Model> m,
                         models::MakeModel(preset_.name, fo_.init_seed + c));
        models_.push_back(m->ToModelState());
      }
    } else {
      std::vector<size_t> all;
      for (size_t i = 0; i < robots_.size(); ++i) all.push_back(i);
      groups_.push_back(all);
    }
    sims_.resize(robots_.size());
    choice_.assign(robots_.size(), 0);
    result->upload_bytes.assign(robots_.size(), 0);
    result->download_bytes.assign(robots_.size(), 0);
    result->first_round_bytes.assign(robots_.size(), 0);
    result->clusters.assign(robots_.size(), 0);
    return OkStatus();
  }

  Status RunRound(int64_t round, FederatedResult* result) {
    const auto start = std::chrono::steady_clock::now();
    if (o_.method == "ifca") RETURN_IF_ERROR(ChooseIfcaModels());
    std::vector<tensor::ModelState> rebuilt;
    for (size_t i = 0; i < robots_.size(); ++i) {
      ASSIGN_OR_RETURN(tensor::ModelState m, TrainAndUpload(i, round, result));
      rebuilt.push_back(std::move(m));
    }
    if (o_.method == "cfl") {
      RETURN_IF_ERROR(SplitCflGroups(round, rebuilt));
      for (size_t g = 0; g < groups_.size(); ++g) {
        for (size_t i : groups_[g]) choice_[i] = static_cast<int>(g);
      }
    }
    RETURN_IF_ERROR(Aggregate(rebuilt));
    RETURN_IF_ERROR(Download(result));
    std::vector<double> losses;
    for (size_t i = 0; i < robots_.size(); ++i) {
      RETURN_IF_ERROR(model_->LoadModelState(models_[choice_[i]]));
      ASSIGN_OR_RETURN(double loss, ValidationLoss(model_.get(), preset_, *robots_[i]));
      losses.push_back(loss);
      result->clusters[i] = choice_[i];
    }
    result->val_loss.push_back(losses);
    if (fo_.progress) {
      fo_.progress(fmt::format("round {}/{}: average validation loss {:.5f}, {} cluster models "
                               "({:.1f} s)",
                               round, fo_.rounds, base::Mean(losses), models_.size(),
                               std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                             start).count()));
    }
    return OkStatus();
  }

  void Finish(FederatedResult* result) {
    for (size_t i = 0; i < robots_.size(); ++i) result->models.push_back(models_[choice_[i]]);
  }

 private:
  // IFCA: every robot scores the k models on its training split and keeps the best.
  Status ChooseIfcaModels() {
    for (size_t i = 0; i < robots_.size(); ++i) {
      const RobotData& r = *robots_[i];
      std::vector<double> losses;
      for (const tensor::ModelState& m : models_) {
        RETURN_IF_ERROR(model_->LoadModelState(m));
        models::Trainer trainer(model_.get(), preset_, models::TrainOptions{});
        ASSIGN_OR_RETURN(double loss, trainer.Evaluate(*r.dataset, r.train_rows));
        losses.push_back(loss);
      }
      choice_[i] = LowestLossIndex(losses);
    }
    return OkStatus();
  }

  // Robot i trains from its cluster's model and uploads; returns the model the server
  // rebuilds from the upload.
  StatusOr<tensor::ModelState> TrainAndUpload(size_t i, int64_t round, FederatedResult* result) {
    const RobotData& r = *robots_[i];
    ClusteredSimRobot& sim = sims_[i];
    const tensor::ModelState& from = models_[choice_[i]];
    if (round > 1) sim.base = from, sim.base_round = round - 1;
    RETURN_IF_ERROR(model_->LoadModelState(from));
    RETURN_IF_ERROR(TrainEpochs(model_.get(), preset_, *r.train, fo_.local_epochs,
                                RobotRoundSeed(round - 1), fo_.train)
                        .status()
                        .WithContext(fmt::format("training {} in round {}", r.member.id, round)));
    ASSIGN_OR_RETURN(std::string blob, robot::EncodeUpdate(model_->ToModelState(), sim.base,
                                                           sim.base_round, fo_.codec,
                                                           &sim.residual));
    result->upload_bytes[i] += blob.size();
    if (round == 1) result->first_round_bytes[i] = blob.size();
    ASSIGN_OR_RETURN(proto::Blob decoded, proto::DecodeBlob(blob));
    if (decoded.kind == proto::BlobKind::kFull) return std::move(decoded.state);
    return proto::ApplyDelta(from, decoded.state);
  }

  // CFL: a group whose updates pass the split test becomes two (the second appended).
  Status SplitCflGroups(int64_t round, const std::vector<tensor::ModelState>& rebuilt) {
    if (round <= o_.cfl_warmup_rounds) return OkStatus();
    const size_t before = groups_.size();
    for (size_t g = 0; g < before; ++g) {
      std::vector<std::vector<float>> updates;
      for (size_t i : groups_[g]) {
        ASSIGN_OR_RETURN(tensor::ModelState dw, proto::ComputeDelta(rebuilt[i], models_[g]));
        updates.push_back(FlatParameters(dw));
      }
      const UpdateNorms norms = ComputeUpdateNorms(updates);
      if (!ShouldSplit(norms, static_cast<int>(updates.size()), o_.cfl_split_ratio,
                       o_.cfl_min_members)) {
        continue;
      }
      ASSIGN_OR_RETURN(auto halves, Bipartition(CosineSimilarities(updates)));
      std::vector<size_t> first, second;
      for (int k : halves[0]) first.push_back(groups_[g][k]);
      for (int k : halves[1]) second.push_back(groups_[g][k]);
      if (fo_.progress) {
        fo_.progress(fmt::format("round {}: cluster {} of {} robots splits into {} + {} "
                                 "(mean update norm {:.4g} < {} x max {:.4g})",
                                 round, g, updates.size(), first.size(), second.size(),
                                 norms.mean_update_norm, o_.cfl_split_ratio,
                                 norms.max_update_norm));
      }
      groups_[g] = first;
      groups_.push_back(second);
      models_.push_back(models_[g]);
    }
    return OkStatus();
  }

  // Each cluster model becomes the sample-weighted mean of the models of its robots.
  Status Aggregate(const std::vector<tensor::ModelState>& rebuilt) {
    for (size_t c = 0; c < models_.size(); ++c) {
      server::ClusterAggregator aggregator(models_[c], server::AggregationOptions{});
      int members = 0;
      for (size_t i = 0; i < robots_.size(); ++i) {
        if (choice_[i] != static_cast<int>(c)) continue;
        const double samples = static_cast<double>(robots_[i]->train_rows.size());
        RETURN_IF_ERROR(aggregator.Add(rebuilt[i], samples));
        ++members;
      }
      if (members == 0) continue;  // IFCA: a model nobody chose stays as it is.
      ASSIGN_OR_RETURN(models_[c], aggregator.Result());
    }
    return OkStatus();
  }

  // The models go down as the server's blobs: IFCA every model to every robot, CFL each
  // robot its cluster's. The robots install what they decode.
  Status Download(FederatedResult* result) {
    std::vector<uint64_t> sizes;
    for (tensor::ModelState& m : models_) {
      const std::string blob = proto::EncodeBlob(m, proto::BlobKind::kFull, 0, DownloadEncoding());
      sizes.push_back(blob.size());
      ASSIGN_OR_RETURN(proto::Blob decoded, proto::DecodeBlob(blob));
      m = std::move(decoded.state);
    }
    for (size_t i = 0; i < robots_.size(); ++i) {
      if (o_.method == "ifca") {
        for (uint64_t s : sizes) result->download_bytes[i] += s;
      } else {
        result->download_bytes[i] += sizes[choice_[i]];
      }
    }
    return OkStatus();
  }

  const std::vector<const RobotData*>& robots_;
  const models::PresetInfo& preset_;
  const ClusteredFlOptions& o_;
  const FederatedOptions& fo_;
  std::unique_ptr<models::Model> model_;  // One network, loaded with each state in turn.
  std::vector<tensor::ModelState> models_;  // The cluster models.
  std::vector<std::vector<size_t>> groups_;  // CFL: the robots of each cluster.
  std::vector<int> choice_;                  // Per robot: its cluster this round.
  std::vector<ClusteredSimRobot> sims_;
};

}  // namespace

int LowestLossIndex(const std::vector<double>& losses) {
  int best = 0;
  for (size_t c = 1; c < losses.size(); ++c) {
    if (losses[c] < losses[best]) best = static_cast<int>(c);
  }
  return best;
}

StatusOr<FederatedResult> RunClusteredFl(const std::vector<const RobotData*>& robots,
                                         const models::PresetInfo& preset,
                                         const ClusteredFlOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  FederatedResult result;
  ClusteredRun run(robots, preset, options);
  RETURN_IF_ERROR(run.Init(&result));
  for (int64_t round = 1; round <= options.fl.rounds; ++round) {
    RETURN_IF_ERROR(run.RunRound(round, &result).WithContext(
        fmt::format("{} round {}", options.method, round)));
  }
  run.Finish(&result);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fedec::experiment
