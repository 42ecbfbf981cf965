// GroupCommitter: group commit of uploads' durable steps over one StateStore (LevelDB's
// writer queue and PostgreSQL's WAL group flush are the models). Connection workers on
// many threads each submit one step (UPLOAD_BEGIN's row and file, a chunk, a commit) and
// block; the first of them that finds no batch running becomes the leader, takes every
// step queued so far, runs them as one batch (StateStore::BeginUploads, AppendChunks,
// CommitUploads: one SQLite commit and one run of back-to-back fdatasyncs for all of
// them) under the store mutex, and hands each caller its result. While one batch syncs
// the next one forms, so the batch size grows with the load and a lone upload pays no
// wait at all. A result is returned only after its whole batch is durable: an ACK sent
// for it still means on disk.
//
// Two steps of the same upload (round, robot) never share a batch (the store requires
// it; a robot reconnecting while its old connection drains can produce that): the later
// one waits for the next batch.
//
// Thread-safety: every method is thread-safe. `store_mu` guards the store for everyone
// (the Federation's store mutex); callers must not hold it when they submit.
#ifndef FEDEC_SERVER_GROUP_COMMIT_H_
#define FEDEC_SERVER_GROUP_COMMIT_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "server/state_store.h"

namespace fedec::server {

// What group commit did so far (for metrics and `fedec bench fleet`).
struct GroupCommitStats {
  uint64_t batches = 0;
  uint64_t operations = 0;  // Steps run, over all batches.
  uint64_t max_batch = 0;   // The most steps one batch ran.
  // Summed over steps: time from submitting to the batch starting (the latency group
  // commit adds), and from submitting to the result (queue + the batch's own work).
  double queued_s = 0;
  double completed_s = 0;
};

class GroupCommitter {
 public:
  // `store` and `store_mu` must outlive the committer.
  GroupCommitter(StateStore* store, std::mutex* store_mu) : store_(store), store_mu_(store_mu) {}

  StatusOr<int64_t> Begin(const UploadManifest& manifest);
  StatusOr<int64_t> Append(int64_t round, std::string_view robot_id, int64_t offset,
                           std::string_view bytes);
  Status Commit(int64_t round, std::string_view robot_id);

  GroupCommitStats stats() const;
  // Steps queued and not yet taken into a batch.
  size_t pending() const;

 private:
  enum class Kind { kBegin, kAppend, kCommit };
  struct Op {
    Kind kind = Kind::kBegin;
    const UploadManifest* manifest = nullptr;  // kBegin.
    StateStore::ChunkWrite chunk;              // kAppend (round and robot for all kinds).
    StatusOr<int64_t> result = int64_t{0};
    bool done = false;
    std::chrono::steady_clock::time_point submitted;
  };
  // Queues `op` and returns once its batch ran (leading one batch or more if it must).
  void Submit(Op& op);
  // The queued steps with distinct uploads, oldest first. REQUIRES: mu_ held.
  std::vector<Op*> TakeBatch();
  // Runs a batch on the store. REQUIRES: store_mu_ not held by the caller.
  void Run(const std::vector<Op*>& batch);

  StateStore* store_;
  std::mutex* store_mu_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Op*> queue_;
  bool leading_ = false;  // A batch is running.
  GroupCommitStats stats_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_GROUP_COMMIT_H_
