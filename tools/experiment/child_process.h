// ChildProcess: a program the experiment runs beside itself (fedec-server, fedec-robot),
// started with fork + execv, its stdout and stderr in a log file. Dropping a running
// child stops it (SIGTERM, then SIGKILL after a grace period) and reaps it, so no
// process outlives the experiment's scope; a child also gets SIGTERM when the experiment
// dies of a signal, destructors or not (PR_SET_PDEATHSIG).
//
// Thread-safety: one thread at a time per object.
#ifndef FEDEC_TOOLS_EXPERIMENT_CHILD_PROCESS_H_
#define FEDEC_TOOLS_EXPERIMENT_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::experiment {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with `argv`, output appended to `log_path`. Errors: fork
  // fails. An exec failure shows as exit code 127 and a line in the log.
  static StatusOr<ChildProcess> Start(const std::vector<std::string>& argv,
                                      const std::string& log_path);
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  // The exit code once the child has exited within `timeout` (128 + signal when killed
  // by one); DEADLINE_EXCEEDED while it still runs.
  StatusOr<int> Wait(std::chrono::milliseconds timeout);
  // SIGTERM, up to `grace` for it to exit, then SIGKILL; reaps it. Idempotent.
  void Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(10000));

  const std::string& log_path() const { return log_path_; }

 private:
  ChildProcess(pid_t pid, std::string log_path) : pid_(pid), log_path_(std::move(log_path)) {}

  pid_t pid_ = -1;  // -1: reaped (or moved from).
  std::string log_path_;
};

// `name` (fedec-server, fedec-robot) beside /proc/self/exe (installed binaries) or in
// the build tree at ../../<build_subdir>/<name> from it (build/tools/fedec/fedec).
StatusOr<std::string> FindSiblingBinary(const std::string& name, const std::string& build_subdir);

// The last `max_lines` lines of a log file ("" when unreadable), for error messages.
std::string LogTail(const std::string& path, int max_lines = 5);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_CHILD_PROCESS_H_
