// Descriptors: how many file descriptors this process may open (the soft RLIMIT_NOFILE)
// and how many it has open, so that a server can keep connections from using up the
// descriptors its own files need. The limit is read at each call: systemd's LimitNOFILE=,
// `ulimit -n` and prlimit(1) from outside are all seen.
//
// Thread-safety: thread-safe.
#ifndef FEDEC_COMMON_BASE_DESCRIPTORS_H_
#define FEDEC_COMMON_BASE_DESCRIPTORS_H_

#include <sys/types.h>

#include <cstdint>
#include <optional>

#include "common/base/statusor.h"

namespace fedec::base {

struct DescriptorLimit {
  std::optional<int64_t> soft;  // nullopt: unlimited.
  std::optional<int64_t> hard;
};

DescriptorLimit CurrentDescriptorLimit();

// Raises the soft limit to `wanted`, or to the hard limit when that is lower; never lowers
// it. The soft limit after the call.
StatusOr<std::optional<int64_t>> RaiseDescriptorLimit(int64_t wanted);

// The descriptors open in process `pid` (the entries of /proc/PID/fd; for this process,
// less the one used to list them).
StatusOr<int> OpenDescriptorCount(pid_t pid);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_DESCRIPTORS_H_
