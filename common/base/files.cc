#include "common/base/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <string>

#include "fmt/format.h"

namespace fedec::base {
namespace {

// Closes a descriptor on every path out of a function.
class FdCloser {
 public:
  explicit FdCloser(int fd) : fd_(fd) {}
  ~FdCloser() {
    if (fd_ >= 0) ::close(fd_);
  }
  FdCloser(const FdCloser&) = delete;
  FdCloser& operator=(const FdCloser&) = delete;
  // Closes now and reports the error (a close error can be a lost write on NFS).
  int CloseNow() {
    int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

Status WriteAll(int fd, std::string_view data, const std::string& path) {
  while (!data.empty()) {
    ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return ErrnoToStatus(errno, fmt::format("writing {}", path));
    }
    data.remove_prefix(static_cast<size_t>(n));
  }
  return OkStatus();
}

}  // namespace

StatusOr<std::string> ReadFileCapped(const std::string& path, uint64_t max_bytes) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrnoToStatus(errno, fmt::format("opening {}", path));
  FdCloser closer(fd);
  struct stat st;
  if (::fstat(fd, &st) != 0) return ErrnoToStatus(errno, fmt::format("stat of {}", path));
  if (S_ISDIR(st.st_mode)) {
    return InvalidArgumentError(fmt::format("reading {}: is a directory", path));
  }
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    return ResourceExhaustedError(fmt::format("reading {}: {} bytes exceeds the cap of {}",
                                              path, st.st_size, max_bytes));
  }
  std::string out;
  out.reserve(static_cast<size_t>(st.st_size));
  char buffer[1 << 16];
  while (true) {
    ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EINTR) continue;
      return ErrnoToStatus(errno, fmt::format("reading {}", path));
    }
    if (n == 0) break;
    if (out.size() + static_cast<size_t>(n) > max_bytes) {
      return ResourceExhaustedError(
          fmt::format("reading {}: grew past the cap of {} bytes", path, max_bytes));
    }
    out.append(buffer, static_cast<size_t>(n));
  }
  return out;
}

StatusOr<std::string> ReadFile(const std::string& path) {
  return ReadFileCapped(path, UINT64_MAX);
}

Status FsyncDirectory(const std::string& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return ErrnoToStatus(errno, fmt::format("opening directory {}", dir));
  FdCloser closer(fd);
  if (::fsync(fd) != 0) {
    // Whatever errno says, a failed fsync means the rename may not be durable.
    return DataLossError(fmt::format("fsync of directory {} failed: {}", dir,
                                     ErrnoToStatus(errno, "fsync").message()));
  }
  return OkStatus();
}

Status WriteFileAtomically(const std::string& path, std::string_view contents,
                           uint32_t mode) {
  static std::atomic<uint64_t> counter{0};
  const std::string dir = DirName(path);
  const std::string tmp =
      fmt::format("{}.tmp.{}.{}", path, ::getpid(), counter.fetch_add(1));
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return ErrnoToStatus(errno, fmt::format("creating {}", tmp));
  FdCloser closer(fd);
  auto fail = [&tmp](Status status) {
    ::unlink(tmp.c_str());
    return status;
  };
  if (Status s = WriteAll(fd, contents, tmp); !s.ok()) return fail(s);
  if (::fchmod(fd, mode) != 0) {
    return fail(ErrnoToStatus(errno, fmt::format("chmod of {}", tmp)));
  }
  if (::fsync(fd) != 0) {
    return fail(DataLossError(fmt::format("fsync of {} failed: {}", tmp,
                                          ErrnoToStatus(errno, "fsync").message())));
  }
  if (closer.CloseNow() != 0) {
    return fail(ErrnoToStatus(errno, fmt::format("closing {}", tmp)));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    return fail(ErrnoToStatus(errno, fmt::format("renaming {} to {}", tmp, path)));
  }
  return FsyncDirectory(dir);
}

Status MakeDirectories(const std::string& dir, uint32_t mode) {
  if (dir.empty()) return InvalidArgumentError("creating a directory: empty path");
  std::string partial;
  size_t pos = 0;
  while (pos != std::string::npos) {
    size_t next = dir.find('/', pos + 1);
    partial = dir.substr(0, next);
    pos = next;
    if (partial.empty() || partial == "/") continue;
    if (::mkdir(partial.c_str(), mode) != 0 && errno != EEXIST) {
      return ErrnoToStatus(errno, fmt::format("creating directory {}", partial));
    }
  }
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0) {
    return ErrnoToStatus(errno, fmt::format("stat of {}", dir));
  }
  if (!S_ISDIR(st.st_mode)) {
    return FailedPreconditionError(fmt::format("{} exists and is not a directory", dir));
  }
  return OkStatus();
}

bool PathExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string DirName(const std::string& path) {
  size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string JoinPath(std::string_view dir, std::string_view name) {
  if (dir.empty()) return std::string(name);
  std::string out(dir);
  if (out.back() != '/') out += '/';
  out += name;
  return out;
}

}  // namespace fedec::base
