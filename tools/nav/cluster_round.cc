#include "tools/nav/cluster_round.h"

#include <chrono>
#include <memory>

#include "common/base/check.h"
#include "common/base/clock.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/upload.h"
#include "server/inproc_upload.h"
#include "server/server_config.h"
#include "server/server_daemon.h"
#include "server/state_store.h"

namespace fedec::nav {
namespace {

constexpr uint32_t kChunkBytes = 256 * 1024;  // robot_config.h chunk_kib = 256.
constexpr uint64_t kRound = 1;                // The federation is new.

StatusOr<std::unique_ptr<server::Federation>> OpenFederation(const models::PresetInfo& preset,
                                                             const ClusterRoundOptions& options,
                                                             int robots, int embedding_dim,
                                                             server::StateStore* store) {
  server::ServerConfig config;
  config.state_dir = options.state_dir;
  config.model = preset.name;
  config.expected_robots = robots;
  config.min_robots = robots;
  config.eps = options.eps;
  config.min_pts = options.min_pts;
  config.embedding_dim = embedding_dim;
  ASSIGN_OR_RETURN(server::FederationOptions fed, server::FederationOptionsFor(config));
  return server::Federation::Create(store, std::move(fed), base::Clock::Real());
}

// Steps 1-3 for one member; returns the blob's size.
StatusOr<uint64_t> TrainAndUpload(const models::PresetInfo& preset,
                                  const ClusterRoundOptions& options, uint64_t seed,
                                  RoundMember* member, double* train_loss,
                                  server::Federation* federation) {
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(preset.name));
  RETURN_IF_ERROR(model->LoadModelState(member->model));
  models::TrainOptions train = options.train;
  train.validation_fraction = 0;
  train.seed = seed;
  models::Trainer trainer(model.get(), preset, train);
  ASSIGN_OR_RETURN(models::TrainReport report, trainer.Train(*member->data));
  *train_loss = report.epochs.empty() ? 0 : report.epochs.back().train_loss;
  member->model = model->ToModelState();
  std::optional<tensor::ModelState> residual;
  ASSIGN_OR_RETURN(std::string blob,
                   robot::EncodeUpdate(member->model, std::nullopt, 0, options.codec, &residual));
  const proto::UploadBegin begin = proto::MakeUploadBegin(kRound, member->id, member->data->size(),
                                                          member->embedding, blob, kChunkBytes);
  return server::UploadInProcess(*federation, begin, blob);
}

}  // namespace

StatusOr<ClusterRoundResult> RunClusterRound(const models::PresetInfo& preset,
                                             const ClusterRoundOptions& options,
                                             std::vector<RoundMember>* members) {
  CHECK_GE(members->size(), 2u);
  const auto start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(base::MakeDirectories(options.state_dir));
  ASSIGN_OR_RETURN(std::unique_ptr<server::StateStore> store,
                   server::StateStore::Open(options.state_dir));
  ASSIGN_OR_RETURN(
      std::unique_ptr<server::Federation> federation,
      OpenFederation(preset, options, static_cast<int>(members->size()),
                     static_cast<int>(members->front().embedding.size()), store.get()));
  ClusterRoundResult result;
  for (size_t i = 0; i < members->size(); ++i) {
    RoundMember& m = (*members)[i];
    CHECK(m.data != nullptr) << m.id;
    double loss = 0;
    StatusOr<uint64_t> bytes =
        TrainAndUpload(preset, options, options.train.seed + i, &m, &loss, federation.get());
    if (!bytes.ok()) return bytes.status().WithContext("the round of " + m.id);
    result.train_loss.push_back(loss);
    result.upload_bytes.push_back(*bytes);
    if (options.progress) {
      options.progress(
          fmt::format("{} trained {} epochs on {} samples (loss {:.5f}), uploaded {} B", m.id,
                      options.train.epochs, m.data->size(), loss, *bytes));
    }
  }
  ASSIGN_OR_RETURN(bool closed, federation->CloseRoundIfDue());
  if (!closed) return InternalError("the round did not close with every member in");
  for (RoundMember& m : *members) {
    ASSIGN_OR_RETURN(proto::ModelMsg msg,
                     federation->WaitForModel(m.id, 0, std::chrono::milliseconds(0)));
    result.clusters.push_back(msg.cluster_id);
    if (msg.cluster_id == proto::kNoiseCluster || msg.blob.empty()) continue;
    ASSIGN_OR_RETURN(proto::Blob blob, proto::DecodeBlob(msg.blob));
    m.model = std::move(blob.state);
  }
  federation->Shutdown();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fedec::nav
