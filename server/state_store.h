// StateStore: the server's durable state — rounds, robot uploads (resumable), and the
// result of each aggregated round as one atomic "generation". Restarting the server on
// the same directory loses nothing it acknowledged (DESIGN.md §8, RELIABILITY.md C1-C3).
//
// The store keeps opaque blob bytes (wire-format weight blobs); it never parses them.
//
// Directory layout (schema version 1):
//   LOCK                         flock held by the process that has the store open
//   state.db                     SQLite: meta, rounds, uploads, generations,
//                                generation_clusters, generation_assignments
//   uploads/<round>/<robot>.part an upload being received, valid up to durable_bytes
//   uploads/<round>/<robot>.blob a committed upload (sha256 verified)
//   generations/<id>/<cluster>.blob  the cluster models of generation <id>
//
// SQLite runs with journal_mode=WAL and synchronous=FULL: every transaction is durable
// when its commit returns (the WAL is fsynced at each commit), a commit costs one fsync
// of one append-only file (a rollback journal costs at least two: journal and database),
// and `fedec status`-style readers never block the writer. The price, a -wal/-shm file
// pair on the same host, is fine for a daemon's private state directory. Its page cache is
// bounded at 64 pages (256 KiB, state_store.cc says why), so memory does not grow with the
// database.
//
// Durability protocol (each step is done before the next, so a crash anywhere leaves a
// state recovery can bring back to "everything acknowledged, nothing half-made"):
//   BeginUpload   row inserted (durable_bytes 0), then the empty .part created + dir fsync
//   AppendChunk   pwrite at the durable offset, fdatasync, then durable_bytes updated in
//                 one transaction; only then is the new offset returned (= may be ACKed)
//   CommitUpload  sha256 of the .part verified, rename to .blob, dir fsync, then the row
//                 marked committed. The sha256 is that of the bytes AppendChunk wrote and
//                 fsynced, hashed as it wrote them, when this process wrote the whole file
//                 in order from byte 0; otherwise (after a restart, a resume across
//                 processes, a non-contiguous write) the .part is read back and hashed
//   RecordGeneration  every cluster blob written with WriteFileAtomically into a fresh
//                 generations/<id>/, then ONE transaction inserts the generation, its
//                 clusters and assignments and marks the round aggregated; until that
//                 commit the generation does not exist
// Group commit (state_store_batch.cc): BeginUploads, AppendChunks and CommitUploads run
// the same steps for many uploads at once, each step for the whole batch before the next
// step starts, so that the batch shares its syncs: one SQLite commit (one WAL fsync) for
// all the rows, one fsync per directory for all the names, and the data fdatasyncs issued
// back to back (ext4 and xfs fold them into one journal commit). Every result of a batch
// is returned only once the whole batch is durable, so a caller that ACKs a result ACKs
// bytes on disk, as with the single calls (which are batches of one).
// Recovery on Open: truncates each .part to its durable_bytes (bytes past the recorded
// offset were never acknowledged), finishes a commit interrupted after the rename,
// deletes temporary files, files without a row, and generation directories without a
// committed generation. An fsync failure is DATA_LOSS: callers fail stop.
//
// Robot ids become file names, so they must match [A-Za-z0-9_-][A-Za-z0-9._-]{0,63}.
//
// Thread-safety: not thread-safe; one owner thread (the server's state loop). One process
// per directory: Open takes an exclusive flock on <dir>/LOCK, and a second Open of a
// directory in use fails with FAILED_PRECONDITION.
#ifndef FEDEC_SERVER_STATE_STORE_H_
#define FEDEC_SERVER_STATE_STORE_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <span>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/base/statusor.h"
#include "common/base/sync_observer.h"
#include "proto_bin/sha256.h"

struct sqlite3;

namespace fedec::server {

inline constexpr int kStateSchemaVersion = 1;

enum class RoundStatus { kOpen, kClosed, kAggregated, kSkipped };
std::string_view RoundStatusName(RoundStatus status);

using Sha256 = proto::Sha256;
std::string Sha256Hex(const Sha256& digest);
// The sha256 of a file's first `bytes` bytes (read in 1 MiB chunks); DATA_LOSS if the
// file is shorter.
StatusOr<Sha256> Sha256OfFile(const std::string& path, int64_t bytes);

struct UploadManifest {
  int64_t round = 0;
  std::string robot_id;
  std::vector<float> embedding;
  int64_t num_samples = 0;
  int64_t total_bytes = 0;  // Of the blob, > 0.
  Sha256 sha256{};          // Of the whole blob.
};

struct UploadRecord {
  UploadManifest manifest;
  int64_t durable_bytes = 0;
  bool committed = false;
};

struct RoundInfo {
  int64_t round = 0;
  RoundStatus status = RoundStatus::kOpen;
};

// The result of one aggregated round.
struct RoundResult {
  int64_t round = 0;
  struct Cluster {
    int cluster_id = 0;
    std::string model_blob;
  };
  std::vector<Cluster> clusters;
  struct Assignment {
    std::string robot_id;
    std::optional<int> cluster_id;  // nullopt: the robot is noise and keeps its model.
  };
  std::vector<Assignment> assignments;
};

struct GenerationInfo {
  int64_t generation = 0;
  int64_t round = 0;
  std::vector<int> cluster_ids;
  std::vector<RoundResult::Assignment> assignments;
};

struct StateStoreOptions {
  // Test hook: called at the named points of the durability protocol ("chunk_written",
  // "chunk_synced", "upload_renamed", "generation_blob_written", "generation_blobs_done")
  // so that crash tests can SIGKILL the process exactly there. Null in production.
  // Tests of the real binary reach the same points through its test-only config key
  // test_crash_point (server/crash_point.h, tests/reliability).
  std::function<void(std::string_view point)> crash_hook;
  // Test seam (RELIABILITY.md C3): told after every fsync of the store's own files and
  // directories (SQLite's are seen through a VFS, tests/server/power_loss_vfs.h). Not
  // owned; must outlive the store. Null in production.
  base::SyncObserver* sync_observer = nullptr;
};

class StateStore {
 public:
  // Opens (creating if needed) the state in `dir` and runs recovery. FAILED_PRECONDITION
  // for a newer or unknown schema version; errors name the path.
  static StatusOr<std::unique_ptr<StateStore>> Open(const std::string& dir,
                                                    StateStoreOptions options = {});
  ~StateStore();
  StateStore(const StateStore&) = delete;
  StateStore& operator=(const StateStore&) = delete;

  // Rounds. OpenRound is idempotent for an open round; ALREADY_EXISTS for one that is no
  // longer open.
  Status OpenRound(int64_t round);
  Status SetRoundStatus(int64_t round, RoundStatus status);
  StatusOr<std::vector<RoundInfo>> ListRounds();

  // Starts or resumes an upload; returns the durable offset to resume from: 0 for a new
  // upload, the acknowledged prefix for the same manifest (same sha256 and size) after a
  // reconnect, total_bytes for an upload already committed (a duplicate after a lost
  // ACK). A different manifest for an uncommitted upload restarts it from 0; for a
  // committed one it is ALREADY_EXISTS. FAILED_PRECONDITION when the round is not open.
  StatusOr<int64_t> BeginUpload(const UploadManifest& manifest);

  // Appends `bytes` at `offset`, which must not be past the durable offset (OUT_OF_RANGE
  // names the expected offset), and must not pass total_bytes. Returns the chunk's end
  // once its bytes are on stable storage. Bytes below the durable offset (a chunk re-sent
  // by a robot that reconnected while its old connection still drained) are not
  // rewritten; a chunk entirely below it is acknowledged at once.
  StatusOr<int64_t> AppendChunk(int64_t round, std::string_view robot_id, int64_t offset,
                                std::string_view bytes);

  // Group commit: the batch forms of BeginUpload, AppendChunk and CommitUpload (see the
  // header comment), one result per input, in order, each what the single call would
  // have returned. REQUIRES: no upload (round, robot) appears twice in one batch.
  // A sync failure (DATA_LOSS) is every result's.
  struct ChunkWrite {
    int64_t round = 0;
    std::string_view robot_id;
    int64_t offset = 0;
    std::string_view bytes;
  };
  struct UploadKey {
    int64_t round = 0;
    std::string_view robot_id;
  };
  std::vector<StatusOr<int64_t>> BeginUploads(std::span<const UploadManifest> manifests);
  std::vector<StatusOr<int64_t>> AppendChunks(std::span<const ChunkWrite> chunks);
  std::vector<Status> CommitUploads(std::span<const UploadKey> uploads);

  // What the store has synced since it opened: fdatasyncs of upload files, fsyncs of
  // directories (and of files written atomically), and SQLite commits (each one fsync
  // of the WAL with synchronous=FULL). Readable from any thread.
  struct SyncCounts {
    uint64_t file_syncs = 0;
    uint64_t directory_syncs = 0;
    uint64_t sqlite_commits = 0;
    uint64_t total() const { return file_syncs + directory_syncs + sqlite_commits; }
  };
  SyncCounts sync_counts() const;

  // Commits a complete upload whose sha256 matches the manifest. INVALID_ARGUMENT on a
  // mismatch (the robot sent other bytes than it declared), after which the upload
  // restarts from 0. FAILED_PRECONDITION while bytes are missing or when the round is no
  // longer open (its committed uploads are the ones that counted). OK if already committed.
  Status CommitUpload(int64_t round, std::string_view robot_id);

  // Forgets an upload, committed or not (its row and its file): one that failed
  // validation must not count after a restart, and the robot may send another.
  Status DiscardUpload(int64_t round, std::string_view robot_id);

  StatusOr<std::optional<UploadRecord>> FindUpload(int64_t round, std::string_view robot_id);
  // The committed uploads of a round, by robot id.
  StatusOr<std::vector<UploadRecord>> ListCommittedUploads(int64_t round);
  StatusOr<std::string> ReadUploadBlob(int64_t round, std::string_view robot_id);
  // The blob of a committed upload found before (FindUpload, ListCommittedUploads),
  // sha256 verified (DATA_LOSS on a mismatch). Reads only the file: safe to call from
  // several threads at once, and alongside the other methods (the file of a committed
  // upload is never written again).
  StatusOr<std::string> ReadCommittedBlob(const UploadRecord& record) const;

  // Records a round's result atomically (see the header comment) and marks the round
  // aggregated. ALREADY_EXISTS if the round already has a generation. Returns its id.
  StatusOr<int64_t> RecordGeneration(const RoundResult& result);
  // The most recent generation, nullopt when there is none.
  StatusOr<std::optional<GenerationInfo>> LatestGeneration();
  StatusOr<std::string> ReadClusterModel(int64_t generation, int cluster_id);

  const std::string& dir() const { return dir_; }

 private:
  StateStore(std::string dir, StateStoreOptions options, int lock_fd);
  Status InitSchema();
  Status Recover();
  Status RecoverUpload(const UploadRecord& record);
  Status RemoveStrayFiles();
  Status ResetUpload(const UploadManifest& manifest);
  // Uploads matching an SQL WHERE clause (empty or with one '?' bound to `round`).
  StatusOr<std::vector<UploadRecord>> QueryUploads(std::string_view where, int64_t round);
  Status MarkCommitted(int64_t round, std::string_view robot_id);
  // The checks of BeginUpload before anything is written: the offset to answer with
  // when nothing needs writing, else nullopt and *reset says whether the row exists.
  StatusOr<std::optional<int64_t>> CheckBegin(const UploadManifest& m, bool* reset);
  Status InsertUploadRow(const UploadManifest& m);
  Status UpdateUploadRow(const UploadManifest& m);
  // The checks of AppendChunk: the bytes still to write (a suffix of `chunk`, at
  // *write_offset) and the chunk's end in *end; nothing to write when empty.
  StatusOr<std::string_view> CheckChunk(const ChunkWrite& chunk, int64_t* write_offset,
                                        int64_t* end, bool* write);
  // The checks and the rename of CommitUpload: true when the upload was renamed (its row
  // still to be marked), false when it was committed already.
  StatusOr<bool> VerifyAndRename(const UploadKey& key);
  // Runs `rows` (statements) in one transaction: one commit, one WAL fsync.
  Status InTransaction(const std::function<Status()>& rows);
  StatusOr<RoundStatus> GetRoundStatus(int64_t round);
  std::string UploadPath(int64_t round, std::string_view robot_id, bool committed) const;
  void CrashPoint(std::string_view point) const;
  // Truncates (or extends) `path` to `size` bytes and fsyncs it.
  Status TruncateDurably(const std::string& path, int64_t size) const;
  // fdatasync / directory fsync (DATA_LOSS on failure), then tell the sync observer.
  Status SyncFile(int fd, const std::string& path) const;
  Status SyncDirectory(const std::string& dir) const;
  // base::WriteFileAtomically (whose last step is the fsync of the directory), then tell
  // the observer: the file's data and its directory entry became durable together.
  Status WriteFileDurably(const std::string& path, std::string_view contents) const;

  // The sha256 of an upload's .part being written in order from byte 0 by this process,
  // by path; CommitUpload uses it instead of reading the file back.
  struct RunningSha {
    int64_t bytes = 0;
    proto::Sha256Hasher hasher;
  };
  void StartRunningSha(const std::string& part);
  // Hashes `bytes`, written at `offset`, into the running sha256 of `path` when they
  // continue it; forgets it otherwise.
  void AdvanceRunningSha(const std::string& path, int64_t offset, std::string_view bytes);

  std::string dir_;
  StateStoreOptions options_;
  std::map<std::string, RunningSha> running_sha_;
  mutable std::atomic<uint64_t> file_syncs_{0};
  mutable std::atomic<uint64_t> directory_syncs_{0};
  std::atomic<uint64_t> sqlite_commits_{0};
  int lock_fd_;
  sqlite3* db_ = nullptr;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_STATE_STORE_H_
