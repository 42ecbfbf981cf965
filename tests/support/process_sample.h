// ProcessSample: what /proc says about a process now: CPU time (user + system), resident
// and peak resident memory (VmRSS, VmHWM), threads and open descriptors. Benchmarks and
// the reliability suites measure the daemons they start from outside with it.
//
// Thread-safety: thread-safe (reads /proc).
#ifndef FEDEC_TESTS_SUPPORT_PROCESS_SAMPLE_H_
#define FEDEC_TESTS_SUPPORT_PROCESS_SAMPLE_H_

#include <sys/types.h>

#include <cstdint>

#include "common/base/statusor.h"

namespace fedec::testing {

struct ProcessSample {
  double cpu_s = 0;  // utime + stime.
  double rss_mb = 0;
  double peak_rss_mb = 0;  // VmHWM: the high-water mark since the process started.
  int64_t threads = 0;
  int64_t open_fds = 0;
};

// What /proc says about `pid` now (MB = 2^20 bytes).
StatusOr<ProcessSample> SampleProcess(pid_t pid);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_PROCESS_SAMPLE_H_
