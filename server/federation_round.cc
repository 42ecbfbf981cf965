// Federation: recovery, closing and aggregating rounds, and what robots are sent.
#include <algorithm>

#include "common/fl/cluster_identity.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_format.h"
#include "server/federation.h"

namespace fedec::server {
namespace {

// Cluster models go out as lossless fp32 blobs: robots take deltas against exactly the
// bytes the server holds. zlib level 1 costs little CPU for what zlib can win on floats.
proto::BlobEncodeOptions ClusterModelEncoding() {
  proto::BlobEncodeOptions options;
  options.codec = proto::TensorCodec::kFp32;
  options.zlib_level = 1;
  return options;
}

}  // namespace

// REQUIRES: mu_ held.
Status Federation::Recover() {
  std::vector<RoundInfo> rounds;
  std::optional<GenerationInfo> latest;
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(rounds, store_->ListRounds());
    ASSIGN_OR_RETURN(latest, store_->LatestGeneration());
  }
  if (latest) InstallGeneration(*latest);
  int64_t open = 0;
  int64_t unfinished = 0;  // Closed but not aggregated: the crash hit the aggregation.
  for (const RoundInfo& r : rounds) {
    if (r.status == RoundStatus::kOpen) open = std::max(open, r.round);
    if (r.status == RoundStatus::kAggregated || r.status == RoundStatus::kSkipped) {
      latest_closed_round_ = std::max(latest_closed_round_, r.round);
    }
    if (r.status == RoundStatus::kClosed) unfinished = r.round;
  }
  const int64_t round = unfinished > 0 ? unfinished : (open > 0 ? open : latest_closed_round_ + 1);
  std::vector<UploadRecord> uploads;
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    if (unfinished == 0 && open == 0) RETURN_IF_ERROR(store_->OpenRound(round));
    ASSIGN_OR_RETURN(uploads, store_->ListCommittedUploads(round));
  }
  std::vector<std::string> robots;
  for (const auto& u : uploads) robots.push_back(u.manifest.robot_id);
  coordinator_ = std::make_unique<RoundCoordinator>(options_.policy, clock_, round, robots);
  OnRoundOpened();
  if (!robots.empty()) first_upload_at_ = clock_->Now();  // Its old clock died with the process.
  if (unfinished > 0) {
    // The store refuses uploads to a closed round, so its committed uploads are exactly
    // the ones that counted: aggregate them again.
    log_.Warning("round {} was closed but not aggregated before a restart; aggregating it",
                 unfinished);
    return AggregateRound(RoundClose{unfinished, CloseReason::kDeadlineQuorum, robots}).status();
  }
  if (latest) RETURN_IF_ERROR(RebuildJoinIndex(latest->round));
  log_.Info("recovered: round {} open with {} committed uploads; latest closed round {}", round,
            robots.size(), latest_closed_round_);
  return OkStatus();
}

void Federation::InstallGeneration(const GenerationInfo& generation) {
  latest_ = generation;
  robot_cluster_.clear();
  for (const auto& a : generation.assignments) {
    if (a.cluster_id) robot_cluster_[a.robot_id] = *a.cluster_id;
    stats_[a.robot_id].cluster = a.cluster_id;
    stats_[a.robot_id].last_round = std::max(stats_[a.robot_id].last_round, generation.round);
  }
  for (int id : generation.cluster_ids) next_cluster_id_ = std::max(next_cluster_id_, id + 1);
  latest_closed_round_ = std::max(latest_closed_round_, generation.round);
}

Status Federation::RebuildJoinIndex(int64_t round) {
  std::vector<UploadRecord> uploads;
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(uploads, store_->ListCommittedUploads(round));
  }
  std::vector<RobotRoundInput> inputs;
  for (const auto& u : uploads) {
    if (robot_cluster_.count(u.manifest.robot_id) == 0) continue;  // Noise or rejected.
    inputs.push_back({u.manifest.robot_id, u.manifest.embedding, u.manifest.num_samples});
  }
  join_clustering_.reset();
  join_robots_.clear();
  if (inputs.empty()) return OkStatus();
  std::vector<Status> rejections;
  ASSIGN_OR_RETURN(RoundClustering clustering, ClusterRobots(inputs, options_.fed_ec, &rejections));
  for (size_t i : clustering.robot_index) join_robots_.push_back(inputs[i].robot_id);
  join_clustering_ = std::move(clustering);
  return OkStatus();
}

StatusOr<bool> Federation::CloseRoundIfDue() {
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<RoundClose> close = coordinator_->Poll();
  if (!close) return false;
  base::Logger log = log_.With("round", close->round);
  if (!close->aggregate()) {
    log.Warning(
        "deadline passed with {} of the {} uploads the quorum needs: round skipped, "
        "robots keep their models",
        close->robots.size(), options_.policy.min_robots);
    std::lock_guard<std::mutex> store_lock(store_mu_);
    RETURN_IF_ERROR(store_->SetRoundStatus(close->round, RoundStatus::kSkipped));
    latest_closed_round_ = close->round;
    coordinator_->AdvanceToNextRound();
    RETURN_IF_ERROR(store_->OpenRound(coordinator_->open_round()));
    if (options_.metrics) {
      RoundFigures figures;
      figures.aggregated = false;
      figures.robots = static_cast<int64_t>(close->robots.size());
      options_.metrics->RoundClosed(figures);
    }
    OnRoundOpened();
    changed_.notify_all();
    return true;
  }
  log.Info("closing ({}): {} uploads", CloseReasonName(close->reason), close->robots.size());
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    RETURN_IF_ERROR(store_->SetRoundStatus(close->round, RoundStatus::kClosed));
  }
  return AggregateRound(*close);
}

// REQUIRES: mu_ held, store_mu_ not held.
StatusOr<bool> Federation::AggregateRound(const RoundClose& close) {
  const int64_t round = close.round;
  const std::optional<GenerationInfo> latest = latest_;
  ASSIGN_OR_RETURN(const std::vector<UploadRecord> records, CommittedUploads(close));
  std::vector<RobotRoundInput> inputs;
  for (const auto& r : records) {
    inputs.push_back({r.manifest.robot_id, r.manifest.embedding, r.manifest.num_samples});
  }
  // Called from the aggregation's threads at once: reading a committed file needs no
  // lock, and the delta bases come from the cache under store_mu_.
  ModelLoader load = [&](size_t i) -> StatusOr<LoadedModel> {
    ASSIGN_OR_RETURN(std::string bytes, store_->ReadCommittedBlob(records[i]));
    return LoadUpload(inputs[i].robot_id, bytes, latest);
  };
  ASSIGN_OR_RETURN(FedEcRoundResult result, RunFedEcRound(inputs, load, options_.fed_ec));
  ASSIGN_OR_RETURN(const fl::ClusterIdMapping ids, StableClusterIds(result));
  RoundResult stored = StoredRoundResult(round, result, ids);
  RETURN_IF_ERROR(PublishGeneration(&stored, &result));
  next_cluster_id_ = std::max(next_cluster_id_, ids.next_id);
  join_clustering_ = result.clustering;
  join_robots_.clear();
  for (size_t i : result.clustering.robot_index) join_robots_.push_back(inputs[i].robot_id);
  RoundFigures figures;
  figures.dbscan_s = result.cluster_seconds;
  figures.aggregation_s = result.average_seconds;
  figures.robots = static_cast<int64_t>(inputs.size());
  figures.clusters = static_cast<int64_t>(result.clusters.size());
  RETURN_IF_ERROR(OpenNextRound(&figures));
  LogAggregation(stored, result.clustering.eps);
  changed_.notify_all();
  return true;
}

// REQUIRES: store_mu_ not held.
StatusOr<std::vector<UploadRecord>> Federation::CommittedUploads(const RoundClose& close) {
  std::vector<UploadRecord> records;
  std::lock_guard<std::mutex> store_lock(store_mu_);
  for (const std::string& robot : close.robots) {
    ASSIGN_OR_RETURN(std::optional<UploadRecord> r, store_->FindUpload(close.round, robot));
    if (r && r->committed) records.push_back(*r);
  }
  return records;
}

// The round's DBSCAN labels mapped onto the previous generation's stable cluster ids.
// REQUIRES: mu_ held.
StatusOr<fl::ClusterIdMapping> Federation::StableClusterIds(const FedEcRoundResult& result) {
  std::vector<std::string> robots;
  std::vector<int> labels;
  for (const auto& r : result.robots) {
    robots.push_back(r.robot_id);
    labels.push_back(r.cluster);
  }
  return fl::MatchClusters(robot_cluster_, robots, labels,
                           std::max(1, result.clustering.dbscan.num_clusters), next_cluster_id_);
}

// What the store records of the round: each cluster's model as the blob robots are sent,
// and every robot's stable cluster (none for noise or a rejected upload, which is logged
// and counted here).
RoundResult Federation::StoredRoundResult(int64_t round, const FedEcRoundResult& result,
                                          const fl::ClusterIdMapping& ids) {
  RoundResult stored;
  stored.round = round;
  for (const ClusterResult& c : result.clusters) {
    stored.clusters.push_back(
        {ids.stable_id[c.cluster],
         proto::EncodeBlob(c.model, proto::BlobKind::kFull, 0, ClusterModelEncoding())});
  }
  for (const auto& r : result.robots) {
    std::optional<int> cluster;
    if (r.cluster != kNoCluster) cluster = ids.stable_id[r.cluster];
    stored.assignments.push_back({r.robot_id, cluster});
    if (!r.rejection.ok()) {
      Count(UploadRejection::kAggregation);
      log_.With("robot", r.robot_id)
          .With("round", round)
          .Warning("upload not aggregated: {}", r.rejection.message());
    }
  }
  return stored;
}

// Records the generation durably, then makes it the one robots are sent. Moves the
// clusters' blobs and models into the cache. REQUIRES: mu_ held, store_mu_ not held.
Status Federation::PublishGeneration(RoundResult* stored, FedEcRoundResult* result) {
  GenerationInfo generation;
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(generation.generation, store_->RecordGeneration(*stored));
  }
  generation.round = stored->round;
  for (const auto& c : stored->clusters) generation.cluster_ids.push_back(c.cluster_id);
  {
    // The new models are the next round's download and the base of its delta uploads:
    // keep them as the cache would after reading and decoding them back (fp32 is lossless),
    // so that the first upload of the round does not pay for decoding its base.
    std::lock_guard<std::mutex> store_lock(store_mu_);
    cached_blobs_.clear();
    cached_models_.clear();
    cache_generation_ = generation.generation;
    for (size_t i = 0; i < stored->clusters.size(); ++i) {
      const int id = stored->clusters[i].cluster_id;
      cached_blobs_[id] =
          std::make_shared<const std::string>(std::move(stored->clusters[i].model_blob));
      cached_models_[id] =
          std::make_shared<const tensor::ModelState>(std::move(result->clusters[i].model));
    }
  }
  generation.assignments = stored->assignments;
  InstallGeneration(generation);
  return OkStatus();
}

// REQUIRES: mu_ held, store_mu_ not held.
Status Federation::OpenNextRound(RoundFigures* figures) {
  coordinator_->AdvanceToNextRound();
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    RETURN_IF_ERROR(store_->OpenRound(coordinator_->open_round()));
  }
  if (options_.metrics) {
    if (first_upload_at_) {
      figures->duration_s =
          std::chrono::duration<double>(clock_->Now() - *first_upload_at_).count();
    }
    options_.metrics->RoundClosed(*figures);
  }
  OnRoundOpened();
  return OkStatus();
}

void Federation::LogAggregation(const RoundResult& stored, double eps) {
  std::string summary;
  for (const auto& c : stored.clusters) {
    int members = 0;
    for (const auto& a : stored.assignments) members += a.cluster_id == c.cluster_id;
    summary += fmt::format(" cluster {}: {} robots;", c.cluster_id, members);
  }
  const auto noise = std::count_if(stored.assignments.begin(), stored.assignments.end(),
                                   [](const auto& a) { return !a.cluster_id; });
  log_.With("round", stored.round)
      .Info("aggregated (eps {:.4f}):{} {} noise or rejected", eps, summary, noise);
}

void Federation::OnRoundOpened() {
  first_upload_at_.reset();
  upload_checks_.clear();
  if (options_.metrics) options_.metrics->SetOpenRound(coordinator_->open_round());
}

// REQUIRES: mu_ held.
StatusOr<std::shared_ptr<const std::string>> Federation::ModelBlobFor(const std::string& robot,
                                                                      int* cluster_id) {
  *cluster_id = proto::kNoiseCluster;
  if (!latest_ || latest_->round != latest_closed_round_) return nullptr;  // Skipped round.
  for (const auto& a : latest_->assignments) {
    if (a.robot_id != robot || !a.cluster_id) continue;
    std::lock_guard<std::mutex> store_lock(store_mu_);
    *cluster_id = *a.cluster_id;
    return CachedClusterBlob(latest_->generation, *a.cluster_id);
  }
  return nullptr;
}

Status Federation::AttachBlob(std::shared_ptr<const std::string> blob, ModelSendPermit* permit,
                              std::chrono::milliseconds max_wait, proto::ModelMsg* msg) {
  if (blob == nullptr) return OkStatus();
  if (permit != nullptr && !permit->held()) {
    if (!model_send_slots_.try_acquire_for(max_wait)) {
      return DeadlineExceededError(
          fmt::format("all {} model sends busy", options_.max_model_sends));
    }
    *permit = ModelSendPermit(&model_send_slots_);
  }
  msg->blob = *blob;
  return OkStatus();
}

StatusOr<proto::ModelMsg> Federation::WaitForModel(const std::string& robot, uint64_t have_round,
                                                   std::chrono::milliseconds max_wait,
                                                   ModelSendPermit* permit) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t have = static_cast<int64_t>(have_round);
  proto::ModelMsg msg;
  msg.round = static_cast<uint64_t>(latest_closed_round_);
  msg.cluster_id = proto::kNoiseCluster;
  // A robot with nothing in the open round has nothing to wait for: it hears the newest
  // closed round (round 0 when none) and uploads for the next one.
  if (latest_closed_round_ <= have && !coordinator_->HasUploaded(robot)) return msg;
  bool news =
      changed_.wait_for(lock, max_wait, [&] { return shutdown_ || latest_closed_round_ > have; });
  if (shutdown_) return UnavailableError("the server is shutting down");
  if (!news) {
    return DeadlineExceededError(fmt::format("round {} still open", coordinator_->open_round()));
  }
  msg.round = static_cast<uint64_t>(latest_closed_round_);
  ASSIGN_OR_RETURN(std::shared_ptr<const std::string> blob, ModelBlobFor(robot, &msg.cluster_id));
  lock.unlock();
  // Copying the blob and sending it happen outside the lock, a bounded number at a time.
  auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      max_wait - (std::chrono::steady_clock::now() - start));
  RETURN_IF_ERROR(
      AttachBlob(std::move(blob), permit, std::max(left, std::chrono::milliseconds(1)), &msg));
  return msg;
}

StatusOr<proto::ModelMsg> Federation::Join(const std::string& robot, const proto::Join& join,
                                           ModelSendPermit* permit,
                                           std::chrono::milliseconds max_wait) {
  RETURN_IF_ERROR(fl::ValidateEmbedding(robot, join.embedding, options_.fed_ec.embedding_limits));
  std::unique_lock<std::mutex> lock(mu_);
  if (!join_clustering_ || !latest_) {
    return NotFoundError("no round has been aggregated yet: nothing to join");
  }
  ASSIGN_OR_RETURN(JoinDecision decision, DecideJoin(*join_clustering_, join.embedding));
  const int label = decision.label;
  proto::ModelMsg msg;
  msg.round = static_cast<uint64_t>(latest_->round);
  msg.cluster_id = proto::kNoiseCluster;
  std::shared_ptr<const std::string> blob;
  for (size_t p = 0; p < join_robots_.size() && label != kNoCluster; ++p) {
    if (join_clustering_->dbscan.labels[p] != label && !join_clustering_->single_cluster) {
      continue;
    }
    auto it = robot_cluster_.find(join_robots_[p]);
    if (it == robot_cluster_.end()) continue;
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(blob, CachedClusterBlob(latest_->generation, it->second));
    msg.cluster_id = it->second;
    break;
  }
  log_.With("robot", robot)
      .Info(
          "joined: {} (nearest robot at {:.4g}, nearest core point at {:.4g}, eps {:.4g}, "
          "join radius {:.4g})",
          msg.cluster_id == proto::kNoiseCluster ? std::string("no cluster near (noise)")
                                                 : fmt::format("cluster {}", msg.cluster_id),
          decision.nearest_distance, decision.nearest_core_distance, decision.eps,
          decision.join_radius);
  lock.unlock();
  Status attached = AttachBlob(std::move(blob), permit, max_wait, &msg);
  if (!attached.ok()) return UnavailableError(attached.message());
  return msg;
}

std::chrono::milliseconds Federation::TimeToNextCheck() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<std::chrono::nanoseconds> left = coordinator_->TimeToDeadline();
  auto cap = std::chrono::milliseconds(1000);
  if (!left) return cap;
  return std::min(cap, std::chrono::duration_cast<std::chrono::milliseconds>(*left) +
                           std::chrono::milliseconds(1));
}

void Federation::Shutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  shutdown_ = true;
  changed_.notify_all();
}

std::string Federation::StatusJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& [id, s] : stats_) {
    robots.push_back({{"id", id},
                      {"cluster", s.cluster ? nlohmann::json(*s.cluster) : nlohmann::json()},
                      {"last_round", s.last_round},
                      {"bytes_received", s.bytes_received}});
  }
  nlohmann::json clusters = nlohmann::json::array();
  if (latest_) {
    for (int id : latest_->cluster_ids) {
      nlohmann::json members = nlohmann::json::array();
      for (const auto& a : latest_->assignments) {
        if (a.cluster_id == id) members.push_back(a.robot_id);
      }
      clusters.push_back({{"id", id}, {"members", members}});
    }
  }
  nlohmann::json status = {{"round", coordinator_->open_round()},
                           {"uploads_in_round", coordinator_->uploads()},
                           {"latest_closed_round", latest_closed_round_},
                           {"robots", robots},
                           {"clusters", clusters}};
  return status.dump();
}

}  // namespace fedec::server
