#include "common/base/descriptors.h"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "fmt/format.h"

namespace fedec::base {
namespace {

std::optional<int64_t> Finite(rlim_t value) {
  if (value == RLIM_INFINITY) return std::nullopt;
  return static_cast<int64_t>(value);
}

}  // namespace

DescriptorLimit CurrentDescriptorLimit() {
  rlimit rl{};
  if (getrlimit(RLIMIT_NOFILE, &rl) != 0) return {};
  return {Finite(rl.rlim_cur), Finite(rl.rlim_max)};
}

StatusOr<std::optional<int64_t>> RaiseDescriptorLimit(int64_t wanted) {
  rlimit rl{};
  if (getrlimit(RLIMIT_NOFILE, &rl) != 0) {
    return InternalError(fmt::format("reading RLIMIT_NOFILE: {}", std::strerror(errno)));
  }
  const rlim_t target = rl.rlim_max == RLIM_INFINITY
                            ? static_cast<rlim_t>(wanted)
                            : std::min(static_cast<rlim_t>(wanted), rl.rlim_max);
  if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < target) {
    const rlim_t before = rl.rlim_cur;
    rl.rlim_cur = target;
    if (setrlimit(RLIMIT_NOFILE, &rl) != 0) {
      return InternalError(fmt::format("raising RLIMIT_NOFILE from {} to {}: {}", before, target,
                                       std::strerror(errno)));
    }
  }
  return Finite(rl.rlim_cur);
}

StatusOr<int> OpenDescriptorCount(pid_t pid) {
  const std::string path = fmt::format("/proc/{}/fd", pid);
  DIR* dir = opendir(path.c_str());
  if (dir == nullptr) return ErrnoToStatus(errno, "listing " + path);
  int entries = 0;
  while (const dirent* e = readdir(dir)) entries += e->d_name[0] != '.';
  closedir(dir);
  return pid == getpid() ? entries - 1 : entries;  // Less the directory stream's own.
}

}  // namespace fedec::base
