// StateStore: group commit, the batch forms of BeginUpload, AppendChunk and CommitUpload
// (see state_store.h). Each function runs one step of the durability protocol for every
// upload of the batch before the next step, so that the steps' syncs are shared:
//   BeginUploads   rows (one transaction), then the empty .part files, then one fsync per
//                  round directory
//   AppendChunks   every pwrite, then every fdatasync, then the durable offsets (one
//                  transaction)
//   CommitUploads  every sha256 check and rename, then one fsync per directory, then the
//                  committed marks (one transaction)
// A result is final only when the whole function returns: nothing of a batch is
// acknowledged before all of it is durable.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <set>

#include "common/base/files.h"
#include "fmt/format.h"
#include "server/state_store.h"
#include "server/state_store_sql.h"

namespace fedec::server {
namespace {

Status CheckRobotId(std::string_view id) {
  bool ok = !id.empty() && id.size() <= 64 && id[0] != '.';
  for (char c : id) {
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
                c == '.');
  }
  if (ok) return OkStatus();
  return InvalidArgumentError(fmt::format(
      "robot id '{}' must match [A-Za-z0-9_-][A-Za-z0-9._-]{{0,63}}", id));
}

Status PwriteAll(int fd, std::string_view bytes, int64_t offset, const std::string& path) {
  while (!bytes.empty()) {
    ssize_t n = ::pwrite(fd, bytes.data(), bytes.size(), offset);
    if (n < 0) {
      if (errno == EINTR) continue;
      return ErrnoToStatus(errno, fmt::format("writing {} at offset {}", path, offset));
    }
    bytes.remove_prefix(static_cast<size_t>(n));
    offset += n;
  }
  return OkStatus();
}

// Sets every still-OK result of a batch to `failure` (a shared step failed).
bool Any(const std::vector<bool>& flags) {
  return std::find(flags.begin(), flags.end(), true) != flags.end();
}

template <typename Result>
void FailAll(std::vector<Result>& results, const std::vector<bool>& pending,
             const Status& failure) {
  for (size_t i = 0; i < results.size(); ++i) {
    if (pending[i]) results[i] = failure;
  }
}

}  // namespace

Status StateStore::InTransaction(const std::function<Status()>& rows) {
  sql::Transaction txn(db_);
  RETURN_IF_ERROR(txn.begun());
  RETURN_IF_ERROR(rows());
  return txn.Commit();
}

Status StateStore::InsertUploadRow(const UploadManifest& m) {
  sql::Statement st(db_, "INSERT INTO uploads VALUES(?, ?, ?, ?, ?, ?, 0, 0)");
  return st.Bind(1, m.round)
      .BindText(2, m.robot_id)
      .BindBlob(3, m.embedding.data(), m.embedding.size() * sizeof(float))
      .Bind(4, m.num_samples)
      .Bind(5, m.total_bytes)
      .BindBlob(6, m.sha256.data(), m.sha256.size())
      .Run();
}

Status StateStore::UpdateUploadRow(const UploadManifest& m) {
  sql::Statement st(db_,
                    "UPDATE uploads SET embedding = ?, num_samples = ?, total_bytes = ?, "
                    "sha256 = ?, durable_bytes = 0, committed = 0 WHERE round = ? AND robot = ?");
  return st.BindBlob(1, m.embedding.data(), m.embedding.size() * sizeof(float))
      .Bind(2, m.num_samples)
      .Bind(3, m.total_bytes)
      .BindBlob(4, m.sha256.data(), m.sha256.size())
      .Bind(5, m.round)
      .BindText(6, m.robot_id)
      .Run();
}

StatusOr<std::optional<int64_t>> StateStore::CheckBegin(const UploadManifest& m, bool* reset) {
  RETURN_IF_ERROR(CheckRobotId(m.robot_id));
  if (m.total_bytes < 1) {
    return InvalidArgumentError(fmt::format("upload from {}: total_bytes {} must be >= 1",
                                            m.robot_id, m.total_bytes));
  }
  ASSIGN_OR_RETURN(RoundStatus status, GetRoundStatus(m.round));
  if (status != RoundStatus::kOpen) {
    return FailedPreconditionError(fmt::format("upload from {} for round {}: the round is {}",
                                               m.robot_id, m.round, RoundStatusName(status)));
  }
  ASSIGN_OR_RETURN(std::optional<UploadRecord> existing, FindUpload(m.round, m.robot_id));
  *reset = existing.has_value();
  if (!existing) return std::optional<int64_t>();
  const bool same = existing->manifest.sha256 == m.sha256 &&
                    existing->manifest.total_bytes == m.total_bytes;
  if (existing->committed) {
    if (same) return std::optional<int64_t>(m.total_bytes);
    return AlreadyExistsError(fmt::format(
        "upload from {} for round {} is already committed with sha256 {}", m.robot_id,
        m.round, Sha256Hex(existing->manifest.sha256)));
  }
  if (same) return std::optional<int64_t>(existing->durable_bytes);
  return std::optional<int64_t>();  // A different manifest: restart from 0.
}

std::vector<StatusOr<int64_t>> StateStore::BeginUploads(
    std::span<const UploadManifest> manifests) {
  std::vector<StatusOr<int64_t>> results(manifests.size(), int64_t{0});
  std::vector<bool> write(manifests.size(), false);
  std::vector<bool> reset(manifests.size(), false);
  for (size_t i = 0; i < manifests.size(); ++i) {
    bool existed = false;
    StatusOr<std::optional<int64_t>> known = CheckBegin(manifests[i], &existed);
    if (!known.ok()) results[i] = known.status();
    else if (known->has_value()) results[i] = **known;
    else write[i] = true, reset[i] = existed;
  }
  // The rows first (one commit): a crash before a .part is truncated leaves
  // durable_bytes 0 and a longer file, which recovery truncates.
  if (!Any(write)) return results;
  Status rows = InTransaction([&]() -> Status {
    for (size_t i = 0; i < manifests.size(); ++i) {
      if (!write[i]) continue;
      RETURN_IF_ERROR(reset[i] ? UpdateUploadRow(manifests[i]) : InsertUploadRow(manifests[i]));
    }
    return OkStatus();
  });
  if (!rows.ok()) {
    FailAll(results, write, rows);
    return results;
  }
  std::set<std::string> new_dirs;
  for (size_t i = 0; i < manifests.size() && rows.ok(); ++i) {
    if (!write[i]) continue;
    const UploadManifest& m = manifests[i];
    const std::string round_dir = fmt::format("{}/uploads/{}", dir_, m.round);
    if (!base::PathExists(round_dir)) {
      rows = base::MakeDirectories(round_dir, 0700);
      if (rows.ok()) rows = SyncDirectory(base::JoinPath(dir_, "uploads"));
    }
    const std::string part = UploadPath(m.round, m.robot_id, false);
    if (rows.ok()) rows = TruncateDurably(part, 0);
    if (!reset[i]) new_dirs.insert(round_dir);  // A new name: its directory is synced.
    StartRunningSha(part);
  }
  for (const std::string& d : new_dirs) {
    if (rows.ok()) rows = SyncDirectory(d);
  }
  if (!rows.ok()) FailAll(results, write, rows);
  return results;
}

StatusOr<std::string_view> StateStore::CheckChunk(const ChunkWrite& c, int64_t* write_offset,
                                                  int64_t* end, bool* write) {
  ASSIGN_OR_RETURN(std::optional<UploadRecord> r, FindUpload(c.round, c.robot_id));
  if (!r) {
    return NotFoundError(fmt::format("chunk from {} for round {}: no upload was begun",
                                     c.robot_id, c.round));
  }
  if (r->committed) {
    return FailedPreconditionError(fmt::format(
        "chunk from {} for round {}: the upload is already committed", c.robot_id, c.round));
  }
  if (c.offset > r->durable_bytes) {
    return OutOfRangeError(fmt::format("chunk from {} for round {} at offset {}: expected "
                                       "the durable offset {}",
                                       c.robot_id, c.round, c.offset, r->durable_bytes));
  }
  *end = c.offset + static_cast<int64_t>(c.bytes.size());
  if (*end > r->manifest.total_bytes) {
    return InvalidArgumentError(fmt::format(
        "chunk from {} for round {}: bytes [{}, {}) pass the declared total {}", c.robot_id,
        c.round, c.offset, *end, r->manifest.total_bytes));
  }
  // Bytes below the durable offset are a retransmission: a robot that reconnected while
  // its old connection was still draining chunks from the socket (found by
  // tests/reliability C1). They are durable already, so they are acknowledged, not
  // rewritten; the sha256 at commit still covers every byte.
  *write = *end > r->durable_bytes;
  if (!*write) return std::string_view();
  *write_offset = r->durable_bytes;
  return c.bytes.substr(static_cast<size_t>(r->durable_bytes - c.offset));
}

std::vector<StatusOr<int64_t>> StateStore::AppendChunks(std::span<const ChunkWrite> chunks) {
  const size_t n = chunks.size();
  std::vector<StatusOr<int64_t>> results(n, int64_t{0});
  std::vector<bool> write(n, false);
  std::vector<std::string_view> bytes(n);
  std::vector<int64_t> offsets(n, 0), fds(n, -1);
  std::vector<std::string> paths(n);
  for (size_t i = 0; i < n; ++i) {
    int64_t end = 0;
    bool w = false;
    StatusOr<std::string_view> rest = CheckChunk(chunks[i], &offsets[i], &end, &w);
    results[i] = rest.ok() ? StatusOr<int64_t>(end) : StatusOr<int64_t>(rest.status());
    if (!rest.ok() || !w) continue;
    paths[i] = UploadPath(chunks[i].round, chunks[i].robot_id, false);
    fds[i] = ::open(paths[i].c_str(), O_WRONLY | O_CLOEXEC);
    Status s = fds[i] < 0 ? ErrnoToStatus(errno, fmt::format("opening {}", paths[i]))
                          : PwriteAll(static_cast<int>(fds[i]), *rest, offsets[i], paths[i]);
    if (!s.ok()) results[i] = s;
    if (s.ok()) bytes[i] = *rest, write[i] = true, CrashPoint("chunk_written");
  }
  // The data syncs back to back: the first one's journal commit carries the others'.
  Status synced;
  for (size_t i = 0; i < n; ++i) {
    if (write[i] && synced.ok()) synced = SyncFile(static_cast<int>(fds[i]), paths[i]);
    if (fds[i] >= 0) ::close(static_cast<int>(fds[i]));
  }
  if (!synced.ok()) {
    FailAll(results, write, synced);
    return results;
  }
  if (!Any(write)) return results;
  for (size_t i = 0; i < n; ++i) {
    if (write[i]) CrashPoint("chunk_synced");
  }
  Status rows = InTransaction([&]() -> Status {
    for (size_t i = 0; i < n; ++i) {
      if (!write[i]) continue;
      sql::Statement st(db_, "UPDATE uploads SET durable_bytes = ? WHERE round = ? AND robot = ?");
      RETURN_IF_ERROR(
          st.Bind(1, *results[i]).Bind(2, chunks[i].round).BindText(3, chunks[i].robot_id).Run());
    }
    return OkStatus();
  });
  if (!rows.ok()) {
    FailAll(results, write, rows);
    return results;
  }
  for (size_t i = 0; i < n; ++i) {
    if (write[i]) AdvanceRunningSha(paths[i], offsets[i], bytes[i]);
  }
  return results;
}

void StateStore::AdvanceRunningSha(const std::string& path, int64_t offset,
                                   std::string_view bytes) {
  auto running = running_sha_.find(path);
  if (running == running_sha_.end()) return;
  if (running->second.bytes != offset) {
    running_sha_.erase(running);  // Not contiguous: the commit reads the file back.
    return;
  }
  running->second.hasher.Update(bytes);
  running->second.bytes = offset + static_cast<int64_t>(bytes.size());
}

StatusOr<bool> StateStore::VerifyAndRename(const UploadKey& key) {
  ASSIGN_OR_RETURN(std::optional<UploadRecord> r, FindUpload(key.round, key.robot_id));
  if (!r) {
    return NotFoundError(fmt::format("commit of {} for round {}: no upload was begun",
                                     key.robot_id, key.round));
  }
  if (r->committed) return false;
  ASSIGN_OR_RETURN(RoundStatus status, GetRoundStatus(key.round));
  if (status != RoundStatus::kOpen) {
    return FailedPreconditionError(fmt::format("commit of {} for round {}: the round is {}",
                                               key.robot_id, key.round, RoundStatusName(status)));
  }
  if (r->durable_bytes != r->manifest.total_bytes) {
    return FailedPreconditionError(fmt::format(
        "commit of {} for round {}: {} of {} bytes received", key.robot_id, key.round,
        r->durable_bytes, r->manifest.total_bytes));
  }
  const std::string part = UploadPath(key.round, key.robot_id, false);
  Sha256 actual;
  auto running = running_sha_.find(part);
  if (running != running_sha_.end() && running->second.bytes == r->manifest.total_bytes) {
    actual = running->second.hasher.Finish();
  } else {
    ASSIGN_OR_RETURN(actual, Sha256OfFile(part, r->manifest.total_bytes));
  }
  if (running != running_sha_.end()) running_sha_.erase(running);
  if (actual != r->manifest.sha256) {
    RETURN_IF_ERROR(ResetUpload(r->manifest));
    return InvalidArgumentError(fmt::format(
        "commit of {} for round {}: sha256 {} of the received bytes is not the declared {}; "
        "the upload restarts from 0",
        key.robot_id, key.round, Sha256Hex(actual), Sha256Hex(r->manifest.sha256)));
  }
  const std::string blob = UploadPath(key.round, key.robot_id, true);
  if (::rename(part.c_str(), blob.c_str()) != 0) {
    return ErrnoToStatus(errno, fmt::format("renaming {} to {}", part, blob));
  }
  return true;
}

std::vector<Status> StateStore::CommitUploads(std::span<const UploadKey> uploads) {
  const size_t n = uploads.size();
  std::vector<Status> results(n);
  std::vector<bool> renamed(n, false);
  std::set<std::string> dirs;
  for (size_t i = 0; i < n; ++i) {
    StatusOr<bool> r = VerifyAndRename(uploads[i]);
    if (!r.ok()) results[i] = r.status();
    renamed[i] = r.ok() && *r;
    if (renamed[i]) dirs.insert(fmt::format("{}/uploads/{}", dir_, uploads[i].round));
  }
  Status synced;
  for (const std::string& d : dirs) {
    if (synced.ok()) synced = SyncDirectory(d);
  }
  if (!synced.ok()) {
    FailAll(results, renamed, synced);
    return results;
  }
  if (!Any(renamed)) return results;
  for (size_t i = 0; i < n; ++i) {
    if (renamed[i]) CrashPoint("upload_renamed");
  }
  Status rows = InTransaction([&]() -> Status {
    for (size_t i = 0; i < n; ++i) {
      if (renamed[i]) RETURN_IF_ERROR(MarkCommitted(uploads[i].round, uploads[i].robot_id));
    }
    return OkStatus();
  });
  if (!rows.ok()) FailAll(results, renamed, rows);
  return results;
}

}  // namespace fedec::server
