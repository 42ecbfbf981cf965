#include "server/federation.h"

#include <algorithm>

#include "common/fl/update_validation.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"

namespace fedec::server {

Federation::Federation(StateStore* store, FederationOptions options, base::Clock* clock)
    : store_(store),
      options_(std::move(options)),
      clock_(clock),
      log_(base::Logger().With("component", "federation")),
      model_send_slots_(std::max(1, options_.max_model_sends)),
      validation_slots_(std::max(1, options_.max_concurrent_validations)) {}

StatusOr<std::unique_ptr<Federation>> Federation::Create(StateStore* store,
                                                         FederationOptions options,
                                                         base::Clock* clock) {
  std::unique_ptr<Federation> f(new Federation(store, std::move(options), clock));
  std::lock_guard<std::mutex> lock(f->mu_);
  RETURN_IF_ERROR(f->Recover().WithContext("recovering the federation state"));
  return f;
}

int64_t Federation::open_round() const {
  std::lock_guard<std::mutex> lock(mu_);
  return coordinator_->open_round();
}

StatusOr<int64_t> Federation::BeginUpload(const std::string& robot,
                                          const proto::UploadBegin& begin) {
  if (begin.robot_id != robot) {
    Count(UploadRejection::kBadManifest);
    return InvalidArgumentError(
        fmt::format("robot {} sent an upload manifest for robot {}", robot, begin.robot_id));
  }
  if (begin.total_bytes == 0 || begin.total_bytes > options_.max_blob_bytes) {
    Count(UploadRejection::kBadManifest);
    return InvalidArgumentError(fmt::format("upload from {}: blob of {} bytes outside [1, {}]",
                                            robot, begin.total_bytes, options_.max_blob_bytes));
  }
  Status embedding =
      fl::ValidateEmbedding(robot, begin.embedding, options_.fed_ec.embedding_limits);
  if (!embedding.ok()) {
    Count(UploadRejection::kBadManifest);
    return embedding;
  }
  const int64_t cap = options_.fed_ec.update_limits.max_num_samples;
  if (begin.num_samples < 1 || static_cast<int64_t>(begin.num_samples) > cap) {
    Count(UploadRejection::kBadManifest);
    return InvalidArgumentError(fmt::format("upload from {}: num_samples {} outside [1, {}]", robot,
                                            begin.num_samples, cap));
  }
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t round = static_cast<int64_t>(begin.round);
  UploadVerdict verdict = coordinator_->Classify(robot, round);
  if (verdict == UploadVerdict::kStaleRound || verdict == UploadVerdict::kFutureRound) {
    Count(UploadRejection::kStaleRound);
    return OutOfRangeError(fmt::format("upload from {} for round {}, but round {} is open", robot,
                                       round, coordinator_->open_round()));
  }
  UploadManifest manifest{round,
                          robot,
                          begin.embedding,
                          static_cast<int64_t>(begin.num_samples),
                          static_cast<int64_t>(begin.total_bytes),
                          begin.blob_sha256};
  lock.unlock();
  // Durable before the reply, in a batch with the other uploads' steps (group_commit.h).
  ASSIGN_OR_RETURN(int64_t offset, committer_.Begin(manifest));
  lock.lock();
  stats_[robot].last_round = std::max(stats_[robot].last_round, round);
  if (round == coordinator_->open_round()) StartUploadCheck(robot, manifest, offset);
  log_.With("robot", robot)
      .With("round", round)
      .Info("upload of {} bytes {} at byte {}", begin.total_bytes,
            offset == 0 ? "starts" : "resumes", offset);
  return offset;
}

StatusOr<int64_t> Federation::AppendChunk(const std::string& robot,
                                          const proto::UploadChunk& chunk) {
  const int64_t round = static_cast<int64_t>(chunk.round);
  int64_t total = 0;
  std::shared_ptr<UploadCheck> check;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (round != coordinator_->open_round()) {
      Count(UploadRejection::kStaleRound);
      return OutOfRangeError(fmt::format("chunk from {} for round {}, but round {} is open", robot,
                                         round, coordinator_->open_round()));
    }
    auto it = upload_checks_.find(robot);
    if (it != upload_checks_.end() && it->second->round() == round) check = it->second;
  }
  // Durable before the reply, in a batch with the other uploads' chunks (group_commit.h).
  ASSIGN_OR_RETURN(
      int64_t durable,
      committer_.Append(round, robot, static_cast<int64_t>(chunk.offset), chunk.bytes));
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(std::optional<UploadRecord> found, store_->FindUpload(round, robot));
    if (!found) return InternalError(fmt::format("upload of {} vanished", robot));
    total = found->manifest.total_bytes;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    stats_[robot].bytes_received += chunk.bytes.size();
  }
  // The bytes are durable: check them while the next chunks are on the wire, outside the
  // locks (other robots' chunks go on meanwhile).
  if (check) check->Feed(static_cast<int64_t>(chunk.offset), chunk.bytes);
  if (durable < total) return durable;
  return CommitAndCount(robot, round, std::move(check));
}

StatusOr<int64_t> Federation::CommitAndCount(const std::string& robot, int64_t round,
                                             std::shared_ptr<UploadCheck> check) {
  ASSIGN_OR_RETURN(const std::optional<GenerationInfo> latest, EndUploadCheck(robot, round, check));
  // Durable before it counts, in a batch with the other uploads' commits. The store
  // refuses it if the round closed meanwhile (FAILED_PRECONDITION: the round is closed).
  if (Status commit = committer_.Commit(round, robot); !commit.ok()) {
    if (commit.code() == StatusCode::kInvalidArgument) Count(UploadRejection::kChecksum);
    if (commit.code() == StatusCode::kFailedPrecondition && round != open_round()) {
      Count(UploadRejection::kStaleRound);
      return StaleUpload(robot, round);
    }
    return commit;
  }
  UploadRecord record;
  const Status valid = ValidateCommitted(robot, round, latest, &record, &check);
  std::lock_guard<std::mutex> lock(mu_);
  if (!valid.ok()) {
    Count(UploadRejection::kInvalidUpdate);
    log_.With("robot", robot)
        .With("round", round)
        .Warning("upload rejected, not counted: {}", valid.message());
    // Forget it in the store too, or a restart would count it (recovery lists committed
    // uploads) and the robot could never replace it.
    std::lock_guard<std::mutex> store_lock(store_mu_);
    RETURN_IF_ERROR(store_->DiscardUpload(round, robot)
                        .WithContext(fmt::format("discarding the rejected upload of {}", robot)));
    return InvalidArgumentError(valid.message());
  }
  RETURN_IF_ERROR(CountUpload(robot, round));
  log_.With("robot", robot)
      .With("round", round)
      .Info("upload committed ({} bytes, {} samples{}); {}/{} robots in",
            record.manifest.total_bytes, record.manifest.num_samples,
            check ? ", checked as it arrived" : "", coordinator_->uploads(),
            options_.policy.expected_robots);
  changed_.notify_all();
  return record.manifest.total_bytes;
}

Status Federation::StaleUpload(const std::string& robot, int64_t round) {
  return OutOfRangeError(
      fmt::format("upload from {} completed after round {} closed", robot, round));
}

// The upload's last byte is in: its check (if it is the one running) ends, and the round
// must still be open. Returns the generation its deltas are against.
StatusOr<std::optional<GenerationInfo>> Federation::EndUploadCheck(
    const std::string& robot, int64_t round, const std::shared_ptr<UploadCheck>& check) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = upload_checks_.find(robot);
  if (it != upload_checks_.end() && it->second == check) upload_checks_.erase(it);
  if (round != coordinator_->open_round()) {
    Count(UploadRejection::kStaleRound);
    return StaleUpload(robot, round);
  }
  return latest_;
}

// The committed upload's record, and whether its update is valid: the end of the check
// that saw every byte as it arrived, or else a decode and validation of the whole blob.
// Drops `check` when it did not see every byte.
Status Federation::ValidateCommitted(const std::string& robot, int64_t round,
                                     const std::optional<GenerationInfo>& latest,
                                     UploadRecord* record, std::shared_ptr<UploadCheck>* check) {
  std::string blob;
  {
    std::lock_guard<std::mutex> store_lock(store_mu_);
    ASSIGN_OR_RETURN(std::optional<UploadRecord> found, store_->FindUpload(round, robot));
    if (!found) return InternalError(fmt::format("upload of {} vanished", robot));
    *record = *found;
    if (*check && (*check)->fed_bytes() != record->manifest.total_bytes) check->reset();
    if (!*check) {
      ASSIGN_OR_RETURN(blob, store_->ReadUploadBlob(round, robot));
    }
  }
  if (*check) return (*check)->Finish();  // Checked as it arrived: only the end is left.
  // Decoding and validating a large model takes a while: do it without the state lock,
  // and a few uploads at a time (each holds the blob, the model and its base).
  validation_slots_.acquire();
  StatusOr<LoadedModel> loaded = LoadUpload(robot, blob, latest);
  blob = std::string();
  Status valid = loaded.status();
  if (valid.ok()) {
    valid = fl::ValidateUpdate(robot, loaded->model, record->manifest.num_samples,
                               loaded->base ? *loaded->base : loaded->model,
                               options_.fed_ec.update_limits);
  }
  validation_slots_.release();
  return valid;
}

// A valid upload counts for the round. REQUIRES: mu_ held.
Status Federation::CountUpload(const std::string& robot, int64_t round) {
  const UploadVerdict verdict = coordinator_->OnUpload(robot, round);
  if (verdict == UploadVerdict::kAccepted) {
    if (!first_upload_at_) first_upload_at_ = clock_->Now();
    if (options_.metrics) options_.metrics->UploadAccepted();
  }
  if (verdict == UploadVerdict::kStaleRound) {
    Count(UploadRejection::kStaleRound);
    return StaleUpload(robot, round);
  }
  return OkStatus();
}

void Federation::StartUploadCheck(const std::string& robot, const UploadManifest& manifest,
                                  int64_t offset) {
  auto it = upload_checks_.find(robot);
  if (it != upload_checks_.end()) {
    if (it->second->round() == manifest.round && it->second->fed_bytes() == offset && offset > 0) {
      return;  // A reconnect that resumes exactly where the check is.
    }
    upload_checks_.erase(it);
  }
  const size_t slots = static_cast<size_t>(std::max(1, options_.max_concurrent_validations));
  if (offset != 0 || upload_checks_.size() >= slots) {
    return;  // Validated when it commits instead.
  }
  proto::BlobDecodeOptions caps;
  caps.max_raw_body_bytes = 2 * options_.max_blob_bytes + (1 << 20);
  caps.max_total_elements = static_cast<uint64_t>(options_.layout.TotalElements());
  std::optional<GenerationInfo> latest = latest_;
  upload_checks_[robot] = std::make_shared<UploadCheck>(
      robot, manifest.round, static_cast<uint64_t>(manifest.total_bytes), &options_.layout,
      options_.fed_ec.update_limits,
      [this, robot, latest](int64_t base_round) { return DeltaBaseFor(robot, base_round, latest); },
      caps);
}

StatusOr<std::shared_ptr<const tensor::ModelState>> Federation::DeltaBaseFor(
    const std::string& robot, int64_t base_round, const std::optional<GenerationInfo>& latest) {
  StatusOr<std::shared_ptr<const tensor::ModelState>> base =
      ClusterModelFor(base_round, robot, latest);
  if (!base.ok()) {
    return InvalidArgumentError(
        fmt::format("update from {} is a delta against round {}: {}; send a full model", robot,
                    base_round, base.status().message()));
  }
  return base;
}

StatusOr<LoadedModel> Federation::LoadUpload(const std::string& robot, const std::string& bytes,
                                             const std::optional<GenerationInfo>& latest) {
  proto::BlobDecodeOptions caps;
  caps.max_raw_body_bytes = 2 * options_.max_blob_bytes + (1 << 20);
  caps.max_total_elements = static_cast<uint64_t>(options_.layout.TotalElements());
  StatusOr<proto::Blob> blob = proto::DecodeBlob(bytes, caps);
  if (!blob.ok()) return blob.status().WithContext(fmt::format("upload from {}", robot));
  RETURN_IF_ERROR(options_.layout.CheckSameLayout(blob->state)
                      .WithContext(fmt::format("update from {}", robot)));
  LoadedModel loaded;
  if (blob->kind == proto::BlobKind::kFull) {
    loaded.model = std::move(blob->state);  // No base known: the delta bound does not apply.
    return loaded;
  }
  ASSIGN_OR_RETURN(std::shared_ptr<const tensor::ModelState> base,
                   DeltaBaseFor(robot, static_cast<int64_t>(blob->base_round), latest));
  ASSIGN_OR_RETURN(loaded.model, proto::ApplyDelta(*base, blob->state));
  loaded.base = std::move(base);
  return loaded;
}

StatusOr<std::shared_ptr<const tensor::ModelState>> Federation::ClusterModelFor(
    int64_t round, const std::string& robot, const std::optional<GenerationInfo>& latest) {
  // Only the latest generation's models are kept in reach: a robot holds the model of
  // the last round it took part in, which is the latest one unless it missed rounds.
  if (!latest || latest->round != round) {
    return NotFoundError(fmt::format("no cluster model of round {} is kept", round));
  }
  auto assigned = std::find_if(latest->assignments.begin(), latest->assignments.end(),
                               [&](const auto& a) { return a.robot_id == robot; });
  if (assigned == latest->assignments.end() || !assigned->cluster_id) {
    return NotFoundError(fmt::format("robot {} had no cluster in round {}", robot, round));
  }
  std::lock_guard<std::mutex> lock(store_mu_);
  return CachedClusterModel(latest->generation, *assigned->cluster_id);
}

StatusOr<std::shared_ptr<const std::string>> Federation::CachedClusterBlob(int64_t generation,
                                                                           int cluster_id) {
  if (cache_generation_ != generation) {
    // A new generation: the old models are no longer anyone's base or download.
    cached_blobs_.clear();
    cached_models_.clear();
    cache_generation_ = generation;
  }
  auto it = cached_blobs_.find(cluster_id);
  if (it != cached_blobs_.end()) return it->second;
  ASSIGN_OR_RETURN(std::string bytes, store_->ReadClusterModel(generation, cluster_id));
  auto blob = std::make_shared<const std::string>(std::move(bytes));
  cached_blobs_[cluster_id] = blob;
  return blob;
}

StatusOr<std::shared_ptr<const tensor::ModelState>> Federation::CachedClusterModel(
    int64_t generation, int cluster_id) {
  ASSIGN_OR_RETURN(std::shared_ptr<const std::string> bytes,
                   CachedClusterBlob(generation, cluster_id));
  auto it = cached_models_.find(cluster_id);
  if (it != cached_models_.end()) return it->second;
  StatusOr<proto::Blob> blob = proto::DecodeBlob(*bytes);
  if (!blob.ok()) {
    return blob.status().WithContext(
        fmt::format("cluster model {} of generation {}", cluster_id, generation));
  }
  auto model = std::make_shared<const tensor::ModelState>(std::move(blob->state));
  cached_models_[cluster_id] = model;
  return model;
}

}  // namespace fedec::server
