// DaemonProcess: a real daemon binary started by an integration test, with a fake
// systemd around it: its NOTIFY_SOCKET is a datagram socket the test reads, so the test
// waits for READY=1 exactly as systemd would, and sees STATUS= and WATCHDOG=1 lines.
// stdout and stderr go to a log file that failing tests print.
//
// The process itself is a testing::ChildProcess: every wait is bounded; the destructor
// SIGKILLs a process still running, and the child gets SIGKILL when the thread that
// started it dies (PR_SET_PDEATHSIG), so neither a failing nor a killed test leaves a
// daemon behind. Start daemons from a long-lived thread.
//
// Thread-safety: one thread per DaemonProcess.
#ifndef FEDEC_TESTS_SUPPORT_DAEMON_PROCESS_H_
#define FEDEC_TESTS_SUPPORT_DAEMON_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tests/support/child_process.h"
#include "common/base/statusor.h"

namespace fedec::testing {

class DaemonProcess {
 public:
  // Starts `binary` with `args`, plus `env` entries ("KEY=value") added to the
  // environment. `name` labels its log file under `log_dir`. A binary that cannot be
  // executed is an error here (NOT_FOUND, PERMISSION_DENIED), not an exit code.
  static StatusOr<DaemonProcess> Start(const std::string& name, const std::string& binary,
                                       const std::vector<std::string>& args,
                                       const std::string& log_dir,
                                       const std::vector<std::string>& env = {});

  DaemonProcess(DaemonProcess&& other) noexcept;
  DaemonProcess& operator=(DaemonProcess&& other) noexcept;
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;
  ~DaemonProcess();

  // Waits for a notify message containing `needle` (e.g. "READY=1"); returns the whole
  // message. DEADLINE_EXCEEDED after `timeout`; FAILED_PRECONDITION if the process
  // exited first (with its exit status and log tail in the message).
  StatusOr<std::string> WaitForNotify(const std::string& needle,
                                      std::chrono::milliseconds timeout);
  // Every notify message received so far, in order.
  const std::vector<std::string>& notifications() const { return notifications_; }

  // Sends a signal (SIGTERM, SIGKILL, SIGSTOP, SIGCONT).
  void Signal(int signal_number);
  // Waits for the exit and returns the raw wait status; DEADLINE_EXCEEDED on timeout.
  StatusOr<int> WaitForExit(std::chrono::milliseconds timeout);
  // True while the process has not been reaped.
  bool running();

  pid_t pid() const { return child_ ? child_->pid() : -1; }
  const std::string& log_path() const { return log_path_; }
  // The last `max_bytes` of the log, for failure messages.
  std::string LogTail(size_t max_bytes = 4000) const;

 private:
  DaemonProcess() = default;
  void DrainNotify(std::chrono::milliseconds timeout);
  // The first notification at or after *seen holding `needle`; *seen moves past those
  // looked at.
  std::optional<std::string> FindNotification(const std::string& needle, size_t* seen) const;
  void CloseNotify();

  std::string name_;
  std::optional<testing::ChildProcess> child_;  // Empty only in a moved-from object.
  int notify_fd_ = -1;
  std::string notify_path_;
  std::string log_path_;
  std::vector<std::string> notifications_;
};

// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then released).
StatusOr<uint16_t> PickFreeLoopbackPort();

// A fresh directory under /tmp, removed with RemoveTree.
StatusOr<std::string> MakeTempDir(const std::string& prefix);
void RemoveTree(const std::string& dir);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_DAEMON_PROCESS_H_
