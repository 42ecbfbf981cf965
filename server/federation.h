// Federation: the server's Fed-EC state machine (paper Algorithm 1 run for real): rounds
// that open and close (RoundCoordinator), resumable durable uploads (StateStore), the
// clustering and per-cluster averaging when a round closes (RunFedEcRound), stable
// cluster identities across rounds, the model each robot is sent, and JOIN for new robots.
// No sockets: connection threads call it with decoded messages.
//
// Errors a robot should hear use these codes (connection code maps them to the wire):
//   OUT_OF_RANGE      the upload is for a round that is not open (ERR_STALE_ROUND)
//   INVALID_ARGUMENT  a bad manifest, chunk or embedding (ERR_REJECTED_UPDATE)
//   NOT_FOUND         no model exists yet (ERR_NOT_FOUND)
//   DEADLINE_EXCEEDED a model wait ended without news; ask again
//   anything else     the server's own trouble (ERR_INTERNAL); DATA_LOSS is fatal
//
// Delta uploads: an update blob's base_round names the round whose cluster model the
// robot trained from; it must be a round the robot was assigned a cluster in (a robot
// only ever receives such models after an upload), so the server finds the base as that
// round's cluster model for the robot. A robot with no such model uploads a full model.
//
// Memory is set by the cluster models, not by the number of robots: aggregation streams
// uploads one at a time (RunFedEcRound); the latest generation's cluster models are kept
// once, encoded (what is sent) and decoded (the base of delta uploads); at most
// max_concurrent_validations uploads are checked while they arrive (UploadCheck, which
// holds one record at a time) and as many decoded at once when they commit (uploads that
// arrived without a check: resumed ones, or beyond that number), and at most
// max_model_sends model messages are held for sending (ModelSendPermit), however many
// robots wait when a round closes.
//
// Thread-safety: every public method is thread-safe (a mutex guards the state, a second
// one the store and the model cache; model waits block on a condition variable without
// holding either). Aggregation runs on the thread that calls CloseRoundIfDue, normally
// the daemon's round thread.
#ifndef FEDEC_SERVER_FEDERATION_H_
#define FEDEC_SERVER_FEDERATION_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <semaphore>
#include <string>
#include <utility>

#include "common/base/clock.h"
#include "common/base/log.h"
#include "common/base/statusor.h"
#include "common/fl/cluster_identity.h"
#include "common/tensor/model_state.h"
#include "proto_bin/message.h"
#include "server/fed_ec_round.h"
#include "server/group_commit.h"
#include "server/metrics.h"
#include "server/round_coordinator.h"
#include "server/state_store.h"
#include "server/upload_check.h"

namespace fedec::server {

struct FederationOptions {
  RoundPolicy policy;
  FedEcOptions fed_ec;
  // Tensor names and shapes every upload must have (the configured preset's).
  tensor::ModelState layout;
  uint64_t max_blob_bytes = proto::kMaxModelBlobBytes;
  // Counted into when set; must outlive the federation.
  ServerMetrics* metrics = nullptr;
  // Model messages (one cluster model each) held in memory for sending at once.
  int max_model_sends = 32;
  // Committed uploads decoded and validated at once (each holds a few models).
  int max_concurrent_validations = 2;
};

// The right to hold one model message while it is sent; given back when destroyed.
// Move-only; an empty permit (default) holds nothing.
class ModelSendPermit {
 public:
  ModelSendPermit() = default;
  ModelSendPermit(ModelSendPermit&& other) noexcept
      : slots_(std::exchange(other.slots_, nullptr)) {}
  ModelSendPermit& operator=(ModelSendPermit&& other) noexcept {
    if (this != &other) {
      Release();
      slots_ = std::exchange(other.slots_, nullptr);
    }
    return *this;
  }
  ~ModelSendPermit() { Release(); }
  bool held() const { return slots_ != nullptr; }

 private:
  friend class Federation;
  explicit ModelSendPermit(std::counting_semaphore<>* slots) : slots_(slots) {}
  void Release() {
    if (slots_ != nullptr) std::exchange(slots_, nullptr)->release();
  }
  std::counting_semaphore<>* slots_ = nullptr;
};

// Counters for `fedec status` and metrics.
struct RobotStats {
  int64_t last_round = 0;
  uint64_t bytes_received = 0;
  std::optional<int> cluster;
};

class Federation {
 public:
  // Recovers from `store` (the open round and its committed uploads, the latest
  // generation) and is ready to serve. `store` and `clock` must outlive it.
  static StatusOr<std::unique_ptr<Federation>> Create(StateStore* store, FederationOptions options,
                                                      base::Clock* clock);

  int64_t open_round() const;

  // UPLOAD_BEGIN: the durable offset to resume from (total_bytes if already committed).
  StatusOr<int64_t> BeginUpload(const std::string& robot, const proto::UploadBegin& begin);
  // UPLOAD_CHUNK: the new durable offset. The last chunk commits the upload (its sha256
  // verified) and counts it for the round, which may close the round.
  StatusOr<int64_t> AppendChunk(const std::string& robot, const proto::UploadChunk& chunk);

  // MODEL_REQUEST: the result of the newest closed round after `have_round`, waiting up
  // to `max_wait` for one: the robot's cluster model, or kNoiseCluster (keep your own).
  // A message carrying a model comes with a send permit in `*permit` (when not null):
  // hold it until the message is sent. Waiting for a permit counts against `max_wait`
  // (DEADLINE_EXCEEDED: ask again).
  StatusOr<proto::ModelMsg> WaitForModel(const std::string& robot, uint64_t have_round,
                                         std::chrono::milliseconds max_wait,
                                         ModelSendPermit* permit = nullptr);
  // JOIN: the cluster model of the nearest cluster (by the newest round's embeddings),
  // with a permit as above; UNAVAILABLE when none is free within `max_wait`.
  StatusOr<proto::ModelMsg> Join(const std::string& robot, const proto::Join& join,
                                 ModelSendPermit* permit = nullptr,
                                 std::chrono::milliseconds max_wait = std::chrono::seconds(10));

  // Closes the open round if it is due and aggregates it; returns true if it closed one.
  // DATA_LOSS (or any store error) means the daemon must stop.
  StatusOr<bool> CloseRoundIfDue();
  // How long the round thread may sleep before the deadline needs checking.
  std::chrono::milliseconds TimeToNextCheck() const;
  // Wakes every model waiter and the round thread (shutdown).
  void Shutdown();

  // The `fedec status` JSON (DESIGN.md §3).
  std::string StatusJson() const;
  // Group commit's figures and the store's syncs so far.
  GroupCommitStats group_commit_stats() const { return committer_.stats(); }
  StateStore::SyncCounts store_sync_counts() const { return store_->sync_counts(); }

 private:
  Federation(StateStore* store, FederationOptions options, base::Clock* clock);
  Status Recover();
  // A closed round's steps: its committed uploads, Fed-EC over them, the stable ids, the
  // generation recorded and published, the next round opened. REQUIRES: mu_ held.
  StatusOr<bool> AggregateRound(const RoundClose& close);
  StatusOr<std::vector<UploadRecord>> CommittedUploads(const RoundClose& close);
  StatusOr<fl::ClusterIdMapping> StableClusterIds(const FedEcRoundResult& result);
  RoundResult StoredRoundResult(int64_t round, const FedEcRoundResult& result,
                                const fl::ClusterIdMapping& ids);
  Status PublishGeneration(RoundResult* stored, FedEcRoundResult* result);
  Status OpenNextRound(RoundFigures* figures);
  void LogAggregation(const RoundResult& stored, double eps);
  // Decodes an uploaded blob into a full model and its base (for deltas, the robot's
  // cluster model of `latest`). Takes store_mu_ for the base; callers must not hold it.
  StatusOr<LoadedModel> LoadUpload(const std::string& robot, const std::string& bytes,
                                   const std::optional<GenerationInfo>& latest);
  StatusOr<std::shared_ptr<const tensor::ModelState>> ClusterModelFor(
      int64_t round, const std::string& robot, const std::optional<GenerationInfo>& latest);
  // ClusterModelFor as the base of a delta upload: INVALID_ARGUMENT (the upload is
  // refused) when there is none. Takes store_mu_; callers must not hold it.
  StatusOr<std::shared_ptr<const tensor::ModelState>> DeltaBaseFor(
      const std::string& robot, int64_t base_round, const std::optional<GenerationInfo>& latest);
  // Starts checking the robot's upload as it arrives when a check is free; keeps the one
  // it has when it resumes exactly where that check is. REQUIRES: mu_ held.
  void StartUploadCheck(const std::string& robot, const UploadManifest& manifest, int64_t offset);
  // The end of AppendChunk once the last byte is durable: commit, validate (with the
  // upload's check when it saw every byte), count.
  StatusOr<int64_t> CommitAndCount(const std::string& robot, int64_t round,
                                   std::shared_ptr<UploadCheck> check);
  // CommitAndCount's steps (federation.cc says which locks each takes).
  StatusOr<std::optional<GenerationInfo>> EndUploadCheck(const std::string& robot, int64_t round,
                                                         const std::shared_ptr<UploadCheck>& check);
  Status ValidateCommitted(const std::string& robot, int64_t round,
                           const std::optional<GenerationInfo>& latest, UploadRecord* record,
                           std::shared_ptr<UploadCheck>* check);
  Status CountUpload(const std::string& robot, int64_t round);
  static Status StaleUpload(const std::string& robot, int64_t round);
  // The encoded and the decoded cluster model `cluster_id` of `generation`, read once per
  // generation. REQUIRES: store_mu_ held.
  StatusOr<std::shared_ptr<const std::string>> CachedClusterBlob(int64_t generation,
                                                                 int cluster_id);
  StatusOr<std::shared_ptr<const tensor::ModelState>> CachedClusterModel(int64_t generation,
                                                                         int cluster_id);
  // The robot's cluster model blob in the latest generation (null for noise or a skipped
  // round), and the round it belongs to. REQUIRES: mu_ held.
  StatusOr<std::shared_ptr<const std::string>> ModelBlobFor(const std::string& robot,
                                                            int* cluster_id);
  // Fills `msg` from `blob`, after taking a permit (within `max_wait`) when asked to.
  Status AttachBlob(std::shared_ptr<const std::string> blob, ModelSendPermit* permit,
                    std::chrono::milliseconds max_wait, proto::ModelMsg* msg);
  void Count(UploadRejection reason) {
    if (options_.metrics) options_.metrics->UploadRejected(reason);
  }
  // The round opens: resets its clock and publishes its number. REQUIRES: mu_ held.
  void OnRoundOpened();
  Status RebuildJoinIndex(int64_t round);
  void InstallGeneration(const GenerationInfo& generation);

  StateStore* store_;
  FederationOptions options_;
  base::Clock* clock_;
  base::Logger log_;

  // Lock order: mu_ (the federation state), then store_mu_ (the StateStore, which is not
  // thread-safe); store_mu_ alone is enough for store reads outside state changes.
  mutable std::mutex mu_;
  mutable std::mutex store_mu_;
  // Uploads' durable steps, batched (takes store_mu_ itself; call without either lock).
  GroupCommitter committer_{store_, &store_mu_};
  std::condition_variable changed_;
  std::unique_ptr<RoundCoordinator> coordinator_;
  std::optional<GenerationInfo> latest_;      // The newest aggregated generation.
  int64_t latest_closed_round_ = 0;           // Aggregated or skipped.
  std::map<std::string, int> robot_cluster_;  // Stable ids of the latest generation.
  std::map<std::string, RobotStats> stats_;
  int next_cluster_id_ = 0;
  // The latest generation's clustering and the robot of each clustered point.
  std::optional<RoundClustering> join_clustering_;
  std::vector<std::string> join_robots_;
  bool shutdown_ = false;
  std::optional<std::chrono::nanoseconds> first_upload_at_;  // Of the open round.
  // The open round's uploads being checked as they arrive, by robot (at most
  // max_concurrent_validations; cleared when a round opens).
  std::map<std::string, std::shared_ptr<UploadCheck>> upload_checks_;

  // The latest generation's cluster models, guarded by store_mu_.
  int64_t cache_generation_ = -1;
  std::map<int, std::shared_ptr<const std::string>> cached_blobs_;
  std::map<int, std::shared_ptr<const tensor::ModelState>> cached_models_;

  std::counting_semaphore<> model_send_slots_;
  std::counting_semaphore<> validation_slots_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_FEDERATION_H_
