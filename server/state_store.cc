#include "server/state_store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "common/base/files.h"
#include "fmt/format.h"
#include "server/state_store_sql.h"

namespace fedec::server {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS rounds(round INTEGER PRIMARY KEY, status TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS uploads(
  round INTEGER NOT NULL, robot TEXT NOT NULL, embedding BLOB NOT NULL,
  num_samples INTEGER NOT NULL, total_bytes INTEGER NOT NULL, sha256 BLOB NOT NULL,
  durable_bytes INTEGER NOT NULL, committed INTEGER NOT NULL,
  PRIMARY KEY(round, robot));
CREATE TABLE IF NOT EXISTS generations(id INTEGER PRIMARY KEY, round INTEGER NOT NULL UNIQUE);
CREATE TABLE IF NOT EXISTS generation_clusters(
  generation INTEGER NOT NULL, cluster INTEGER NOT NULL, bytes INTEGER NOT NULL,
  sha256 BLOB NOT NULL, PRIMARY KEY(generation, cluster));
CREATE TABLE IF NOT EXISTS generation_assignments(
  generation INTEGER NOT NULL, robot TEXT NOT NULL, cluster INTEGER,
  PRIMARY KEY(generation, robot));
)sql";

// SQLite's page cache per connection. SQLite's default (2 000 KiB) is reached only as the
// database grows (about 10 MB after 200 rounds x 20 robots), so the cache filled round
// after round and took the server's RSS with it (+0.46 MiB over a soak, README
// "Reliability", Soak). The state loop reads the current round's rows by primary key and
// writes a few pages per transaction: 64 pages hold the B-tree interiors and that working
// set. The whole cache is one allocation made when the connection opens (see
// ConfigureSqliteOnce): at this size it is above the server's mmap threshold, so its pages
// never sit between, and fragment, the arenas' short-lived blocks.
constexpr int kSqliteCachePages = 64;

// SQLite's process-wide page-cache setting: a single bulk allocation of
// kSqliteCachePages lines per connection. sqlite3_config only works before SQLite is
// initialised; if something in this process used SQLite first (a test), pages are
// allocated one by one instead, which changes where they live, not how many there are.
void ConfigureSqliteOnce() {
  static const bool configured = [] {
    return sqlite3_config(SQLITE_CONFIG_PAGECACHE, nullptr, 0, kSqliteCachePages) == SQLITE_OK;
  }();
  (void)configured;
}

constexpr const char* kRoundStatusNames[] = {"open", "closed", "aggregated", "skipped"};

StatusOr<RoundStatus> ParseRoundStatus(const std::string& text) {
  for (int i = 0; i < 4; ++i) {
    if (text == kRoundStatusNames[i]) return static_cast<RoundStatus>(i);
  }
  return DataLossError(fmt::format("state: unknown round status '{}'", text));
}

UploadRecord ReadUploadRow(const sql::Statement& st) {
  // Columns: round, robot, embedding, num_samples, total_bytes, sha256, durable, committed.
  UploadRecord r;
  r.manifest.round = st.Int(0);
  r.manifest.robot_id = st.Text(1);
  const std::string emb = st.Blob(2);
  r.manifest.embedding.resize(emb.size() / sizeof(float));
  std::copy(emb.begin(), emb.begin() + r.manifest.embedding.size() * sizeof(float),
            reinterpret_cast<char*>(r.manifest.embedding.data()));
  r.manifest.num_samples = st.Int(3);
  r.manifest.total_bytes = st.Int(4);
  const std::string sha = st.Blob(5);
  std::copy_n(sha.begin(), std::min<size_t>(sha.size(), 32), r.manifest.sha256.begin());
  r.durable_bytes = st.Int(6);
  r.committed = st.Int(7) != 0;
  return r;
}

constexpr const char* kUploadColumns =
    "round, robot, embedding, num_samples, total_bytes, sha256, durable_bytes, committed";

}  // namespace

std::string_view RoundStatusName(RoundStatus status) {
  return kRoundStatusNames[static_cast<int>(status)];
}


std::string Sha256Hex(const Sha256& digest) {
  std::string hex;
  for (uint8_t b : digest) hex += fmt::format("{:02x}", b);
  return hex;
}

StatusOr<Sha256> Sha256OfFile(const std::string& path, int64_t bytes) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrnoToStatus(errno, fmt::format("opening {}", path));
  proto::Sha256Hasher hasher;
  std::vector<unsigned char> buffer(1 << 20);
  int64_t done = 0;
  Status status;
  while (done < bytes && status.ok()) {
    const size_t want = static_cast<size_t>(std::min<int64_t>(bytes - done, buffer.size()));
    ssize_t n = ::pread(fd, buffer.data(), want, done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) status = ErrnoToStatus(errno, fmt::format("reading {}", path));
    else if (n == 0) status = DataLossError(fmt::format("{} ends at {} bytes, expected {}",
                                                        path, done, bytes));
    else {
      hasher.Update(buffer.data(), static_cast<size_t>(n));
      done += n;
    }
  }
  ::close(fd);
  RETURN_IF_ERROR(status);
  return hasher.Finish();
}

StatusOr<std::unique_ptr<StateStore>> StateStore::Open(const std::string& dir,
                                                       StateStoreOptions options) {
  for (const char* sub : {"", "uploads", "generations"}) {
    RETURN_IF_ERROR(base::MakeDirectories(base::JoinPath(dir, sub), 0700));
  }
  const std::string lock_path = base::JoinPath(dir, "LOCK");
  int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (lock_fd < 0) return ErrnoToStatus(errno, fmt::format("opening {}", lock_path));
  if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd);
    return FailedPreconditionError(
        fmt::format("state directory {} is in use by another process ({} is locked)", dir,
                    lock_path));
  }
  std::unique_ptr<StateStore> store(new StateStore(dir, std::move(options), lock_fd));
  ConfigureSqliteOnce();
  const std::string db_path = base::JoinPath(dir, "state.db");
  if (sqlite3_open_v2(db_path.c_str(), &store->db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    return sql::Error(store->db_, fmt::format("opening {}", db_path));
  }
  // Every commit is one WAL fsync (synchronous=FULL): counted for sync_counts().
  sqlite3_commit_hook(
      store->db_,
      [](void* counter) {
        static_cast<std::atomic<uint64_t>*>(counter)->fetch_add(1, std::memory_order_relaxed);
        return 0;  // 0: let the commit proceed.
      },
      &store->sqlite_commits_);
  RETURN_IF_ERROR(store->InitSchema().WithContext(fmt::format("opening state {}", dir)));
  RETURN_IF_ERROR(store->Recover().WithContext(fmt::format("recovering state {}", dir)));
  return store;
}

StateStore::StateStore(std::string dir, StateStoreOptions options, int lock_fd)
    : dir_(std::move(dir)), options_(std::move(options)), lock_fd_(lock_fd) {}

StateStore::SyncCounts StateStore::sync_counts() const {
  return {file_syncs_.load(), directory_syncs_.load(), sqlite_commits_.load()};
}

StateStore::~StateStore() {
  sqlite3_close(db_);
  ::close(lock_fd_);  // Releases the flock.
}

Status StateStore::InitSchema() {
  RETURN_IF_ERROR(sql::Exec(db_, "PRAGMA journal_mode=WAL"));
  RETURN_IF_ERROR(sql::Exec(db_, "PRAGMA synchronous=FULL"));
  RETURN_IF_ERROR(
      sql::Exec(db_, fmt::format("PRAGMA cache_size={}", kSqliteCachePages).c_str()));
  RETURN_IF_ERROR(sql::Exec(db_, kSchema));
  sql::Statement get(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
  ASSIGN_OR_RETURN(bool found, get.Step());
  if (!found) {
    sql::Statement put(db_, "INSERT INTO meta(key, value) VALUES('schema_version', ?)");
    return put.BindText(1, std::to_string(kStateSchemaVersion)).Run();
  }
  if (get.Text(0) != std::to_string(kStateSchemaVersion)) {
    return FailedPreconditionError(fmt::format(
        "schema version {} is not the supported {}", get.Text(0), kStateSchemaVersion));
  }
  return OkStatus();
}

void StateStore::CrashPoint(std::string_view point) const {
  if (options_.crash_hook) options_.crash_hook(point);
}

std::string StateStore::UploadPath(int64_t round, std::string_view robot_id,
                                   bool committed) const {
  return fmt::format("{}/uploads/{}/{}.{}", dir_, round, robot_id,
                     committed ? "blob" : "part");
}

Status StateStore::SyncFile(int fd, const std::string& path) const {
  if (::fdatasync(fd) != 0) {
    return DataLossError(fmt::format("fdatasync of {} failed: {}", path,
                                     ErrnoToStatus(errno, "fdatasync").message()));
  }
  file_syncs_.fetch_add(1, std::memory_order_relaxed);
  if (options_.sync_observer) options_.sync_observer->FileSynced(path);
  return OkStatus();
}

Status StateStore::SyncDirectory(const std::string& dir) const {
  RETURN_IF_ERROR(base::FsyncDirectory(dir));
  directory_syncs_.fetch_add(1, std::memory_order_relaxed);
  if (options_.sync_observer) options_.sync_observer->DirectorySynced(dir);
  return OkStatus();
}

// The observer hears of the temporary file's fsync inside WriteFileAtomically only now:
// until the directory fsync its name was not durable, so a power cut in between would
// have found the image from before the call, which the observer already has.
Status StateStore::WriteFileDurably(const std::string& path, std::string_view contents) const {
  RETURN_IF_ERROR(base::WriteFileAtomically(path, contents, 0600));
  file_syncs_.fetch_add(1, std::memory_order_relaxed);
  directory_syncs_.fetch_add(1, std::memory_order_relaxed);
  if (options_.sync_observer) {
    options_.sync_observer->FileSynced(path);
    options_.sync_observer->DirectorySynced(base::DirName(path));
  }
  return OkStatus();
}

Status StateStore::TruncateDurably(const std::string& path, int64_t size) const {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) return ErrnoToStatus(errno, fmt::format("opening {}", path));
  Status s;
  if (::ftruncate(fd, size) != 0) {
    s = ErrnoToStatus(errno, fmt::format("truncating {} to {} bytes", path, size));
  }
  if (s.ok()) s = SyncFile(fd, path);
  ::close(fd);
  return s;
}

// ---- Rounds ----

StatusOr<RoundStatus> StateStore::GetRoundStatus(int64_t round) {
  sql::Statement st(db_, "SELECT status FROM rounds WHERE round = ?");
  ASSIGN_OR_RETURN(bool found, st.Bind(1, round).Step());
  if (!found) return NotFoundError(fmt::format("round {} does not exist", round));
  return ParseRoundStatus(st.Text(0));
}

Status StateStore::OpenRound(int64_t round) {
  if (round < 1) return InvalidArgumentError(fmt::format("round {} must be >= 1", round));
  StatusOr<RoundStatus> status = GetRoundStatus(round);
  if (status.ok()) {
    if (*status == RoundStatus::kOpen) return OkStatus();
    return AlreadyExistsError(
        fmt::format("round {} is already {}", round, RoundStatusName(*status)));
  }
  if (status.status().code() != StatusCode::kNotFound) return status.status();
  sql::Statement st(db_, "INSERT INTO rounds(round, status) VALUES(?, 'open')");
  return st.Bind(1, round).Run();
}

Status StateStore::SetRoundStatus(int64_t round, RoundStatus status) {
  RETURN_IF_ERROR(GetRoundStatus(round).status());
  sql::Statement st(db_, "UPDATE rounds SET status = ? WHERE round = ?");
  return st.BindText(1, RoundStatusName(status)).Bind(2, round).Run();
}

StatusOr<std::vector<RoundInfo>> StateStore::ListRounds() {
  sql::Statement st(db_, "SELECT round, status FROM rounds ORDER BY round");
  std::vector<RoundInfo> out;
  while (true) {
    ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    ASSIGN_OR_RETURN(RoundStatus status, ParseRoundStatus(st.Text(1)));
    out.push_back({st.Int(0), status});
  }
  return out;
}

// ---- Uploads ----

StatusOr<std::vector<UploadRecord>> StateStore::QueryUploads(std::string_view where,
                                                             int64_t round) {
  const std::string text = fmt::format("SELECT {} FROM uploads {} ORDER BY round, robot",
                                       kUploadColumns, where);
  sql::Statement st(db_, text.c_str());
  if (where.find('?') != std::string_view::npos) st.Bind(1, round);
  std::vector<UploadRecord> out;
  while (true) {
    ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    out.push_back(ReadUploadRow(st));
  }
  return out;
}

StatusOr<std::optional<UploadRecord>> StateStore::FindUpload(int64_t round,
                                                             std::string_view robot_id) {
  const std::string text =
      fmt::format("SELECT {} FROM uploads WHERE round = ? AND robot = ?", kUploadColumns);
  sql::Statement st(db_, text.c_str());
  ASSIGN_OR_RETURN(bool found, st.Bind(1, round).BindText(2, robot_id).Step());
  if (!found) return std::optional<UploadRecord>();
  return std::optional<UploadRecord>(ReadUploadRow(st));
}

StatusOr<std::vector<UploadRecord>> StateStore::ListCommittedUploads(int64_t round) {
  return QueryUploads("WHERE round = ? AND committed = 1", round);
}

Status StateStore::ResetUpload(const UploadManifest& m) {
  // The row first: a crash before the truncation leaves durable_bytes 0 and a longer
  // file, which recovery truncates; the other order could lose acknowledged bytes.
  sql::Statement st(db_,
                    "UPDATE uploads SET embedding = ?, num_samples = ?, total_bytes = ?, "
                    "sha256 = ?, durable_bytes = 0, committed = 0 WHERE round = ? AND robot = ?");
  RETURN_IF_ERROR(st.BindBlob(1, m.embedding.data(), m.embedding.size() * sizeof(float))
                      .Bind(2, m.num_samples)
                      .Bind(3, m.total_bytes)
                      .BindBlob(4, m.sha256.data(), m.sha256.size())
                      .Bind(5, m.round)
                      .BindText(6, m.robot_id)
                      .Run());
  const std::string part = UploadPath(m.round, m.robot_id, false);
  RETURN_IF_ERROR(TruncateDurably(part, 0));
  StartRunningSha(part);
  return OkStatus();
}

void StateStore::StartRunningSha(const std::string& part) {
  RunningSha& r = running_sha_[part];
  r.bytes = 0;
  r.hasher = proto::Sha256Hasher();
}

StatusOr<int64_t> StateStore::BeginUpload(const UploadManifest& m) {
  return std::move(BeginUploads(std::span<const UploadManifest>(&m, 1))[0]);
}

StatusOr<int64_t> StateStore::AppendChunk(int64_t round, std::string_view robot_id,
                                          int64_t offset, std::string_view bytes) {
  const ChunkWrite chunk{round, robot_id, offset, bytes};
  return std::move(AppendChunks(std::span<const ChunkWrite>(&chunk, 1))[0]);
}

Status StateStore::DiscardUpload(int64_t round, std::string_view robot_id) {
  running_sha_.erase(UploadPath(round, robot_id, false));
  // The row first: a crash after it leaves a file without a row, which recovery deletes.
  sql::Statement st(db_, "DELETE FROM uploads WHERE round = ? AND robot = ?");
  RETURN_IF_ERROR(st.Bind(1, round).BindText(2, robot_id).Run());
  for (bool committed : {false, true}) {
    const std::string path = UploadPath(round, robot_id, committed);
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
      return ErrnoToStatus(errno, fmt::format("discarding {}", path));
    }
  }
  return SyncDirectory(fmt::format("{}/uploads/{}", dir_, round));
}

Status StateStore::MarkCommitted(int64_t round, std::string_view robot_id) {
  sql::Statement st(db_, "UPDATE uploads SET committed = 1 WHERE round = ? AND robot = ?");
  return st.Bind(1, round).BindText(2, robot_id).Run();
}

Status StateStore::CommitUpload(int64_t round, std::string_view robot_id) {
  const UploadKey key{round, robot_id};
  return std::move(CommitUploads(std::span<const UploadKey>(&key, 1))[0]);
}

StatusOr<std::string> StateStore::ReadUploadBlob(int64_t round, std::string_view robot_id) {
  ASSIGN_OR_RETURN(std::optional<UploadRecord> r, FindUpload(round, robot_id));
  if (!r || !r->committed) {
    return NotFoundError(fmt::format("no committed upload of {} for round {}", robot_id,
                                     round));
  }
  return ReadCommittedBlob(*r);
}

StatusOr<std::string> StateStore::ReadCommittedBlob(const UploadRecord& r) const {
  const std::string path = UploadPath(r.manifest.round, r.manifest.robot_id, true);
  ASSIGN_OR_RETURN(std::string bytes,
                   base::ReadFileCapped(path, static_cast<uint64_t>(r.manifest.total_bytes)));
  if (proto::Sha256Of(bytes) != r.manifest.sha256) {
    return DataLossError(fmt::format("{}: sha256 does not match the committed upload", path));
  }
  return bytes;
}

}  // namespace fedec::server
