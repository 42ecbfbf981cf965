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
// Thread-safety: every public method is thread-safe (a mutex guards the state, a second
// one the store; model waits block on a condition variable without holding either). Aggregation runs on the
// thread that calls CloseRoundIfDue, normally the daemon's round thread.
#ifndef FEDEC_SERVER_FEDERATION_H_
#define FEDEC_SERVER_FEDERATION_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "common/base/clock.h"
#include "common/base/log.h"
#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/message.h"
#include "server/fed_ec_round.h"
#include "server/round_coordinator.h"
#include "server/state_store.h"

namespace fedec::server {

struct FederationOptions {
  RoundPolicy policy;
  FedEcOptions fed_ec;
  // Tensor names and shapes every upload must have (the configured preset's).
  tensor::ModelState layout;
  uint64_t max_blob_bytes = proto::kMaxModelBlobBytes;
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
  static StatusOr<std::unique_ptr<Federation>> Create(StateStore* store,
                                                      FederationOptions options,
                                                      base::Clock* clock);

  int64_t open_round() const;

  // UPLOAD_BEGIN: the durable offset to resume from (total_bytes if already committed).
  StatusOr<int64_t> BeginUpload(const std::string& robot, const proto::UploadBegin& begin);
  // UPLOAD_CHUNK: the new durable offset. The last chunk commits the upload (its sha256
  // verified) and counts it for the round, which may close the round.
  StatusOr<int64_t> AppendChunk(const std::string& robot, const proto::UploadChunk& chunk);

  // MODEL_REQUEST: the result of the newest closed round after `have_round`, waiting up
  // to `max_wait` for one: the robot's cluster model, or kNoiseCluster (keep your own).
  StatusOr<proto::ModelMsg> WaitForModel(const std::string& robot, uint64_t have_round,
                                         std::chrono::milliseconds max_wait);
  // JOIN: the cluster model of the nearest cluster (by the newest round's embeddings).
  StatusOr<proto::ModelMsg> Join(const std::string& robot, const proto::Join& join);

  // Closes the open round if it is due and aggregates it; returns true if it closed one.
  // DATA_LOSS (or any store error) means the daemon must stop.
  StatusOr<bool> CloseRoundIfDue();
  // How long the round thread may sleep before the deadline needs checking.
  std::chrono::milliseconds TimeToNextCheck() const;
  // Wakes every model waiter and the round thread (shutdown).
  void Shutdown();

  // The `fedec status` JSON (DESIGN.md §3).
  std::string StatusJson() const;

 private:
  Federation(StateStore* store, FederationOptions options, base::Clock* clock);
  Status Recover();
  StatusOr<bool> AggregateRound(const RoundClose& close);
  // Decodes an uploaded blob into a full model and its base (for deltas, the robot's
  // cluster model of `latest`). Takes store_mu_ for the base; callers must not hold it.
  StatusOr<LoadedModel> LoadUpload(const std::string& robot, const std::string& bytes,
                                   const std::optional<GenerationInfo>& latest);
  StatusOr<tensor::ModelState> ClusterModelFor(int64_t round, const std::string& robot,
                                               const std::optional<GenerationInfo>& latest);
  StatusOr<proto::ModelMsg> ModelMessageFor(const std::string& robot);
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
  std::condition_variable changed_;
  std::unique_ptr<RoundCoordinator> coordinator_;
  std::optional<GenerationInfo> latest_;        // The newest aggregated generation.
  int64_t latest_closed_round_ = 0;             // Aggregated or skipped.
  std::map<std::string, int> robot_cluster_;    // Stable ids of the latest generation.
  std::map<std::string, RobotStats> stats_;
  int next_cluster_id_ = 0;
  // The latest generation's clustering and the robot of each clustered point.
  std::optional<RoundClustering> join_clustering_;
  std::vector<std::string> join_robots_;
  bool shutdown_ = false;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_FEDERATION_H_
