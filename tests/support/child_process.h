// ChildProcess: a program this process starts and owns (a daemon under test, the
// fedec-server a benchmark measures, the robots of an experiment). It is started with
// fork + execve from an absolute or relative path (never searched in PATH), with the
// parent's environment plus given "KEY=value" entries, and its stdout and stderr each
// inherited, discarded, appended to a file, or captured in memory.
//
// Ownership is strict: the child dies with its owner. Dropping a running child SIGKILLs
// and reaps it, and the kernel sends it `death_signal` (PR_SET_PDEATHSIG) when the THREAD
// that started it exits, so a process killed before its destructors run leaves nothing
// behind either. Start children from a long-lived thread.
//
// Start reports what the child could not do before running the program (no such file,
// not executable, a failed redirect) as an error naming the program and the errno, not as
// an exit code. Waits are bounded; on Linux >= 5.3 they block on a pidfd, elsewhere they
// poll every few milliseconds. Captured output is read while Wait / Stop / running() run:
// a child writing more than a pipe's buffer (64 KiB) between two of those calls blocks
// until the next.
//
// Thread-safety: one thread at a time per object (the object is movable, not copyable).
#ifndef FEDEC_TESTS_SUPPORT_CHILD_PROCESS_H_
#define FEDEC_TESTS_SUPPORT_CHILD_PROCESS_H_

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::testing {

// How a child ended: the raw waitpid(2) status and what it means.
class ExitStatus {
 public:
  explicit ExitStatus(int wait_status) : wait_status_(wait_status) {}

  int wait_status() const { return wait_status_; }
  bool exited() const;      // By exit(); exit_code() is meaningful.
  int exit_code() const;    // -1 unless exited().
  bool signaled() const;    // Killed by a signal; term_signal() is meaningful.
  int term_signal() const;  // 0 unless signaled().
  bool success() const { return exited() && exit_code() == 0; }
  // The shell's convention: the exit code, or 128 + the signal that killed it.
  int ShellCode() const;
  // "exit code 3", "killed by signal 9 (Killed)".
  std::string ToString() const;

 private:
  int wait_status_;
};

// Where one of the child's output streams goes.
struct ChildOutput {
  enum class Kind {
    kInherit,       // The parent's own stream.
    kDiscard,       // /dev/null.
    kAppendToFile,  // `path`, created with mode 0644 if absent.
    kCapture,       // A pipe read into ChildProcess::captured_stdout() / captured_stderr().
    kLikeStdout,    // (stderr only) The same file or pipe as stdout: one interleaved stream.
  };
  Kind kind = Kind::kInherit;
  std::string path;

  static ChildOutput Inherit() { return {}; }
  static ChildOutput Discard() { return {Kind::kDiscard, ""}; }
  static ChildOutput AppendToFile(std::string path) { return {Kind::kAppendToFile, path}; }
  static ChildOutput Capture() { return {Kind::kCapture, ""}; }
  static ChildOutput LikeStdout() { return {Kind::kLikeStdout, ""}; }
};

struct ChildOptions {
  // argv[0] is the program's path. REQUIRES: not empty.
  std::vector<std::string> argv;
  // "KEY=value" entries added to the parent's environment; each replaces the parent's
  // entry of the same KEY.
  std::vector<std::string> env;
  ChildOutput stdout_to;
  ChildOutput stderr_to;
  // Sent to the child when the starting thread exits; 0 for none.
  int death_signal = SIGKILL;
};

class ChildProcess {
 public:
  // Starts the program. Errors: NOT_FOUND when argv[0] does not exist, PERMISSION_DENIED
  // when it is not executable, others (fork, pipe, an output file, exec) from errno; each
  // names the program, e.g. "starting /x/fedec-server: execve: No such file or directory".
  static StatusOr<ChildProcess> Start(ChildOptions options);

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;  // Kills a child it held.
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // SIGKILLs and reaps a child still running.

  // How it ended, once it has within `timeout` (at once if it already had);
  // DEADLINE_EXCEEDED naming the program and the timeout while it still runs.
  StatusOr<ExitStatus> Wait(std::chrono::milliseconds timeout);
  // OK when it exits with code 0 within `timeout`; otherwise an error naming the program
  // and how it ended (ABORTED) or the timeout (DEADLINE_EXCEEDED).
  Status WaitForSuccess(std::chrono::milliseconds timeout);
  // SIGTERM, up to `grace` for it to exit, then SIGKILL; reaps it and returns how it
  // ended (at once if it already had).
  ExitStatus Stop(std::chrono::milliseconds grace);
  // Sends `signal_number`. FAILED_PRECONDITION once the child has been reaped (its pid
  // may belong to another process by then).
  Status Signal(int signal_number);

  // True until the child has been seen to exit (it is reaped then).
  bool running();
  // How it ended, once it has been reaped.
  const std::optional<ExitStatus>& exit_status() const { return exit_status_; }

  pid_t pid() const { return pid_; }
  // "/bin/sh -c 'exit 3'"-like text of argv for messages (long commands are shortened).
  const std::string& command() const { return command_; }
  // What a kCapture stream has produced so far.
  const std::string& captured_stdout() const { return captured_[0]; }
  const std::string& captured_stderr() const { return captured_[1]; }

 private:
  ChildProcess() = default;
  // Reads what the capture pipes hold and reaps the child if it exited, waiting up to
  // `timeout` for either to happen. True once reaped.
  bool Poll(std::chrono::milliseconds timeout);
  void ReadCaptures();
  void Reap(int wait_status);
  void KillAndReap();
  void CloseFds();

  pid_t pid_ = -1;
  int pidfd_ = -1;                 // -1 when the kernel has no pidfd_open.
  int capture_fds_[2] = {-1, -1};  // Read ends for stdout, stderr.
  std::string command_;
  std::string captured_[2];
  std::optional<ExitStatus> exit_status_;
};

// The executable `name` beside the running binary (/proc/self/exe), as installed
// binaries are, or in the build tree at <dir of the binary>/../../<build_subdir>/<name>
// (build/tools/fedec/fedec finds build/server/fedec-server with build_subdir "server").
// NOT_FOUND naming both places otherwise.
StatusOr<std::string> FindSiblingBinary(std::string_view name, std::string_view build_subdir);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_CHILD_PROCESS_H_
