// ServerProcess: a fedec-server child process run by `fedec bench fleet`, measured from
// outside through /proc: CPU time (user + system), resident and peak resident memory
// (VmRSS, VmHWM), threads and open descriptors. Its /metrics endpoint is scraped over
// loopback HTTP (Scrape, MetricValue).
//
// The process is a testing::ChildProcess: every wait is bounded, and a server still running
// is SIGKILLed when the ServerProcess is dropped or the thread that started it exits, so
// a failed benchmark never leaves one behind.
//
// Thread-safety: not thread-safe; Sample() may be called from any one thread at a time.
#ifndef FEDEC_TESTS_SUPPORT_SERVER_PROCESS_H_
#define FEDEC_TESTS_SUPPORT_SERVER_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tests/support/child_process.h"
#include "tests/support/process_sample.h"
#include "common/base/statusor.h"

namespace fedec::testing {

class ServerProcess {
 public:
  // Starts `binary` with `args`, stdout and stderr appended to `log_path`, and waits up
  // to `timeout` for GET /metrics on `metrics_port` to answer (the server is serving).
  static StatusOr<ServerProcess> Start(const std::string& binary,
                                       const std::vector<std::string>& args,
                                       const std::string& log_path, uint16_t metrics_port,
                                       std::chrono::milliseconds timeout);
  ServerProcess(ServerProcess&& other) noexcept = default;
  ServerProcess& operator=(ServerProcess&& other) = delete;
  ServerProcess(const ServerProcess&) = delete;

  pid_t pid() const { return child_.pid(); }
  StatusOr<testing::ProcessSample> Sample() const { return testing::SampleProcess(pid()); }
  // The /metrics text (the HTTP body).
  StatusOr<std::string> Scrape() const;
  // SIGTERM, then waits up to `timeout` for a clean exit (code 0): OK, or how it ended
  // instead (ABORTED), or DEADLINE_EXCEEDED.
  Status Stop(std::chrono::milliseconds timeout);

 private:
  ServerProcess(testing::ChildProcess child, uint16_t metrics_port)
      : child_(std::move(child)), metrics_port_(metrics_port) {}
  testing::ChildProcess child_;
  uint16_t metrics_port_ = 0;
};

// The value of the sample `name` (with its labels, e.g. `x_total{reason="a"}`) in a
// Prometheus text exposition; nullopt when absent.
std::optional<double> MetricValue(std::string_view text, std::string_view name);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_SERVER_PROCESS_H_
