// StateStore: recovery on Open (see state_store.h): bring the files back in line with
// the database, which is the source of truth for what was acknowledged.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "common/base/files.h"
#include "fmt/format.h"
#include "server/state_store.h"
#include "server/state_store_sql.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;

// -1 when the file does not exist.
int64_t FileSize(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int64_t>(st.st_size);
}

StatusOr<std::vector<fs::path>> ListDirectory(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    out.push_back(it->path());
  }
  if (ec) return ErrnoToStatus(ec.value(), fmt::format("listing {}", dir.string()));
  return out;
}

Status RemoveAll(const fs::path& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) return ErrnoToStatus(ec.value(), fmt::format("removing {}", path.string()));
  return OkStatus();
}

}  // namespace

Status StateStore::RecoverUpload(const UploadRecord& r) {
  const UploadManifest& m = r.manifest;
  const std::string part = UploadPath(m.round, m.robot_id, false);
  const std::string blob = UploadPath(m.round, m.robot_id, true);
  if (r.committed) {
    if (FileSize(blob) != m.total_bytes) {
      return DataLossError(fmt::format("committed upload {} holds {} bytes, expected {}",
                                       blob, FileSize(blob), m.total_bytes));
    }
    return OkStatus();
  }
  if (FileSize(blob) == m.total_bytes && r.durable_bytes == m.total_bytes) {
    // A crash between the rename and the commit record: the rename happened only after
    // the sha256 was verified; verify again and finish the commit.
    StatusOr<Sha256> sha = Sha256OfFile(blob, m.total_bytes);
    if (sha.ok() && *sha == m.sha256) return MarkCommitted(m.round, m.robot_id);
  }
  if (FileSize(blob) >= 0) RETURN_IF_ERROR(RemoveAll(blob));
  const int64_t size = FileSize(part);
  if (size < 0 && r.durable_bytes == 0) return TruncateDurably(part, 0);  // Not yet made.
  if (size < r.durable_bytes) {
    return DataLossError(fmt::format("{} holds {} bytes but {} were acknowledged", part,
                                     size, r.durable_bytes));
  }
  if (size > r.durable_bytes) {
    // Bytes past the durable offset were never acknowledged: drop them.
    RETURN_IF_ERROR(TruncateDurably(part, r.durable_bytes));
  }
  return OkStatus();
}

Status StateStore::RemoveStrayFiles() {
  ASSIGN_OR_RETURN(std::vector<UploadRecord> uploads, QueryUploads("", 0));
  std::set<std::string> keep;
  for (const UploadRecord& r : uploads) {
    keep.insert(UploadPath(r.manifest.round, r.manifest.robot_id, r.committed));
  }
  const fs::path upload_root = fs::path(dir_) / "uploads";
  ASSIGN_OR_RETURN(std::vector<fs::path> round_dirs, ListDirectory(upload_root));
  for (const fs::path& round_dir : round_dirs) {
    ASSIGN_OR_RETURN(std::vector<fs::path> files, ListDirectory(round_dir));
    for (const fs::path& file : files) {
      if (!keep.count(file.string())) RETURN_IF_ERROR(RemoveAll(file));
    }
    RETURN_IF_ERROR(SyncDirectory(round_dir.string()));
  }
  std::set<std::string> generations;
  sql::Statement st(db_, "SELECT id FROM generations");
  while (true) {
    ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    generations.insert(std::to_string(st.Int(0)));
  }
  const fs::path gen_root = fs::path(dir_) / "generations";
  ASSIGN_OR_RETURN(std::vector<fs::path> gen_dirs, ListDirectory(gen_root));
  for (const fs::path& gen_dir : gen_dirs) {
    if (!generations.count(gen_dir.filename().string())) {
      RETURN_IF_ERROR(RemoveAll(gen_dir));  // A generation that never committed.
      continue;
    }
    ASSIGN_OR_RETURN(std::vector<fs::path> files, ListDirectory(gen_dir));
    for (const fs::path& file : files) {
      if (file.filename().string().find(".tmp.") != std::string::npos) {
        RETURN_IF_ERROR(RemoveAll(file));
      }
    }
  }
  RETURN_IF_ERROR(SyncDirectory(gen_root.string()));
  return SyncDirectory(upload_root.string());
}

Status StateStore::Recover() {
  ASSIGN_OR_RETURN(std::vector<UploadRecord> uploads, QueryUploads("", 0));
  for (const UploadRecord& r : uploads) {
    const std::string round_dir = fmt::format("{}/uploads/{}", dir_, r.manifest.round);
    RETURN_IF_ERROR(base::MakeDirectories(round_dir, 0700));
    RETURN_IF_ERROR(RecoverUpload(r));
  }
  return RemoveStrayFiles();
}

}  // namespace fedec::server
