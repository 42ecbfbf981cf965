#include "tests/support/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

#include "common/base/check.h"
#include "fmt/format.h"

extern char** environ;

namespace fedec::testing {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

// Without a pidfd, waits poll this often.
constexpr milliseconds kPollSlice(10);
constexpr int kLostWaitStatus = -1;  // Reaped by someone else: how it ended is unknown.

// What the child failed to do before exec, sent to the parent on a close-on-exec pipe.
struct ChildFailure {
  int stage;  // Index into kStages.
  int errno_value;
};
constexpr const char* kStages[] = {"redirecting stdout", "redirecting stderr", "execve"};

// `arg` as a shell would need it written: bare when it is plain, else in single quotes.
void AppendQuoted(const std::string& arg, std::string* out) {
  if (!arg.empty() && arg.find_first_of(" \t\n'\"\\$;&|<>*?") == std::string::npos) {
    out->append(arg);
    return;
  }
  out->push_back('\'');
  for (char c : arg) {
    if (c == '\'') {
      out->append("'\\''");
    } else {
      out->push_back(c);
    }
  }
  out->push_back('\'');
}

std::string CommandText(const std::vector<std::string>& argv) {
  constexpr size_t kMaxChars = 240;
  std::string text;
  for (const std::string& a : argv) {
    if (!text.empty()) text.push_back(' ');
    AppendQuoted(a, &text);
  }
  if (text.size() > kMaxChars) {
    text.resize(kMaxChars);
    text.append("...");
  }
  return text;
}

// The parent's environment with `extra` added, an entry of `extra` replacing the
// parent's entry of the same key.
std::vector<std::string> ChildEnvironment(const std::vector<std::string>& extra) {
  auto key_of = [](std::string_view entry) { return entry.substr(0, entry.find('=')); };
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view key = key_of(*e);
    const bool replaced = std::any_of(extra.begin(), extra.end(),
                                      [&](const std::string& x) { return key_of(x) == key; });
    if (!replaced) env.emplace_back(*e);
  }
  env.insert(env.end(), extra.begin(), extra.end());
  return env;
}

// Rounded up, so that a wait never spins through its last fraction of a millisecond.
milliseconds TimeLeft(SteadyClock::time_point deadline) {
  return std::max(milliseconds(0), std::chrono::ceil<milliseconds>(deadline - SteadyClock::now()));
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// Closes the descriptors it holds when it goes out of scope.
struct FdSet {
  std::vector<int> fds;
  int Add(int fd) {
    fds.push_back(fd);
    return fd;
  }
  ~FdSet() {
    for (int fd : fds) {
      if (fd >= 0) ::close(fd);
    }
  }
};

// The descriptor one of the child's streams is to become (-1: leave it), opened here in
// the parent; a capture's read end goes to `*read_end`.
StatusOr<int> OpenOutput(const ChildOutput& out, const std::string& doing, FdSet& fds,
                         int* read_end) {
  switch (out.kind) {
    case ChildOutput::Kind::kInherit:
    case ChildOutput::Kind::kLikeStdout:
      return -1;
    case ChildOutput::Kind::kDiscard:
    case ChildOutput::Kind::kAppendToFile: {
      const std::string path = out.kind == ChildOutput::Kind::kDiscard ? "/dev/null" : out.path;
      const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd < 0) return ErrnoToStatus(errno, doing + ": opening " + path + " for its output");
      return fds.Add(fd);
    }
    case ChildOutput::Kind::kCapture: {
      int pipe_fds[2];
      if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return ErrnoToStatus(errno, doing + ": pipe2");
      ::fcntl(pipe_fds[0], F_SETFL, O_NONBLOCK);
      *read_end = pipe_fds[0];
      return fds.Add(pipe_fds[1]);
    }
  }
  return -1;
}

[[noreturn]] void ReportFailure(int report_fd, int stage) {
  const ChildFailure failure{stage, errno};
  ssize_t ignored = ::write(report_fd, &failure, sizeof(failure));
  (void)ignored;
  ::_exit(127);
}

// What the child reported on `fd` before exec, or nullopt once exec closed it unwritten.
std::optional<ChildFailure> ReadFailure(int fd) {
  ChildFailure failure{};
  ssize_t n;
  do {
    n = ::read(fd, &failure, sizeof(failure));
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(sizeof(failure))) return std::nullopt;
  return failure;
}

// In the child, between fork and exec: async-signal-safe calls only.
[[noreturn]] void RunChild(pid_t parent, int death_signal, int stdout_fd, int stderr_fd,
                           bool stderr_like_stdout, char** argv, char** envp, int report_fd) {
  auto fail = [report_fd](int stage) { ReportFailure(report_fd, stage); };
  if (death_signal != 0) ::prctl(PR_SET_PDEATHSIG, death_signal);
  if (::getppid() != parent) ::_exit(127);  // The parent died before prctl took effect.
  sigset_t all;
  ::sigemptyset(&all);
  ::sigprocmask(SIG_SETMASK, &all, nullptr);  // A mask the parent's threads use is not its.
  if (stdout_fd >= 0 && ::dup2(stdout_fd, STDOUT_FILENO) < 0) fail(0);
  if (stderr_like_stdout && ::dup2(STDOUT_FILENO, STDERR_FILENO) < 0) fail(1);
  if (stderr_fd >= 0 && ::dup2(stderr_fd, STDERR_FILENO) < 0) fail(1);
  ::execve(argv[0], argv, envp);
  ReportFailure(report_fd, 2);
}

}  // namespace

bool ExitStatus::exited() const { return wait_status_ >= 0 && WIFEXITED(wait_status_); }
int ExitStatus::exit_code() const { return exited() ? WEXITSTATUS(wait_status_) : -1; }
bool ExitStatus::signaled() const { return wait_status_ >= 0 && WIFSIGNALED(wait_status_); }
int ExitStatus::term_signal() const { return signaled() ? WTERMSIG(wait_status_) : 0; }
int ExitStatus::ShellCode() const {
  if (exited()) return exit_code();
  return signaled() ? 128 + term_signal() : -1;
}

std::string ExitStatus::ToString() const {
  if (exited()) return fmt::format("exit code {}", exit_code());
  if (signaled()) {
    return fmt::format("killed by signal {} ({})", term_signal(), ::strsignal(term_signal()));
  }
  if (wait_status_ == kLostWaitStatus) return "an unknown end (reaped elsewhere)";
  return fmt::format("wait status {:#x}", wait_status_);
}

StatusOr<ChildProcess> ChildProcess::Start(ChildOptions options) {
  CHECK(!options.argv.empty()) << "starting a child process with no program";
  CHECK(options.stdout_to.kind != ChildOutput::Kind::kLikeStdout);
  ChildProcess child;
  child.command_ = CommandText(options.argv);
  const std::string doing = "starting " + child.command_;
  FdSet fds;  // The parent's copies of the child's ends: closed once it has them.
  ASSIGN_OR_RETURN(int stdout_fd,
                   OpenOutput(options.stdout_to, doing, fds, &child.capture_fds_[0]));
  ASSIGN_OR_RETURN(int stderr_fd,
                   OpenOutput(options.stderr_to, doing, fds, &child.capture_fds_[1]));
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) return ErrnoToStatus(errno, doing + ": pipe2");
  fds.Add(report[1]);
  FdSet report_read;
  report_read.Add(report[0]);

  std::vector<std::string> env_text = ChildEnvironment(options.env);
  std::vector<char*> argv = Pointers(options.argv);
  std::vector<char*> envp = Pointers(env_text);
  const bool stderr_like_stdout = options.stderr_to.kind == ChildOutput::Kind::kLikeStdout;
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return ErrnoToStatus(errno, doing + ": fork");
  if (pid == 0) {
    RunChild(parent, options.death_signal, stdout_fd, stderr_fd, stderr_like_stdout, argv.data(),
             envp.data(), report[1]);
  }
  child.pid_ = pid;
  for (int& fd : fds.fds) fd = (::close(fd), -1);  // EOF on `report` once exec succeeds.
  if (std::optional<ChildFailure> failure = ReadFailure(report[0])) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    child.Reap(status);
    return ErrnoToStatus(failure->errno_value, doing + ": " + kStages[failure->stage]);
  }
  child.pidfd_ = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));  // -1: poll instead.
  return child;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept { *this = std::move(other); }

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this == &other) return *this;
  KillAndReap();
  CloseFds();
  pid_ = std::exchange(other.pid_, -1);
  pidfd_ = std::exchange(other.pidfd_, -1);
  for (int i = 0; i < 2; ++i) {
    capture_fds_[i] = std::exchange(other.capture_fds_[i], -1);
    captured_[i] = std::move(other.captured_[i]);
  }
  command_ = std::move(other.command_);
  exit_status_ = std::exchange(other.exit_status_, std::nullopt);
  return *this;
}

ChildProcess::~ChildProcess() {
  KillAndReap();
  CloseFds();
}

void ChildProcess::KillAndReap() {
  if (!running()) return;
  ::kill(pid_, SIGKILL);
  while (!Poll(milliseconds(1000))) {
  }
}

void ChildProcess::CloseFds() {
  for (int* fd : {&pidfd_, &capture_fds_[0], &capture_fds_[1]}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

void ChildProcess::ReadCaptures() {
  char buffer[16384];
  for (int i = 0; i < 2; ++i) {
    while (capture_fds_[i] >= 0) {
      const ssize_t n = ::read(capture_fds_[i], buffer, sizeof(buffer));
      if (n > 0) {
        captured_[i].append(buffer, static_cast<size_t>(n));
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        if (n == 0 || errno != EAGAIN) capture_fds_[i] = (::close(capture_fds_[i]), -1);
        break;
      }
    }
  }
}

void ChildProcess::Reap(int wait_status) {
  exit_status_ = ExitStatus(wait_status);
  ReadCaptures();  // What it wrote before exiting is still in the pipes.
  if (pidfd_ >= 0) pidfd_ = (::close(pidfd_), -1);
}

bool ChildProcess::Poll(milliseconds timeout) {
  if (exit_status_) return true;
  pollfd waits[3];
  nfds_t count = 0;
  for (int fd : {pidfd_, capture_fds_[0], capture_fds_[1]}) {
    if (fd >= 0) waits[count++] = pollfd{fd, POLLIN, 0};
  }
  const milliseconds slice = pidfd_ >= 0 ? timeout : std::min(timeout, kPollSlice);
  ::poll(waits, count, static_cast<int>(slice.count()));
  ReadCaptures();
  int status = 0;
  pid_t done;
  do {
    done = ::waitpid(pid_, &status, WNOHANG);
  } while (done < 0 && errno == EINTR);
  if (done == pid_) Reap(status);
  if (done < 0) Reap(kLostWaitStatus);  // ECHILD: someone else reaped it (a bug there).
  return exit_status_.has_value();
}

bool ChildProcess::running() { return pid_ > 0 && !Poll(milliseconds(0)); }

StatusOr<ExitStatus> ChildProcess::Wait(milliseconds timeout) {
  CHECK(pid_ > 0) << "waiting on a moved-from ChildProcess";
  const auto deadline = SteadyClock::now() + timeout;
  while (!Poll(TimeLeft(deadline))) {
    if (SteadyClock::now() >= deadline) {
      return DeadlineExceededError(
          fmt::format("{} (pid {}) still running after {} ms", command_, pid_, timeout.count()));
    }
  }
  return *exit_status_;
}

Status ChildProcess::WaitForSuccess(milliseconds timeout) {
  ASSIGN_OR_RETURN(ExitStatus status, Wait(timeout));
  if (status.success()) return OkStatus();
  return AbortedError(fmt::format("{} ended with {}", command_, status.ToString()));
}

ExitStatus ChildProcess::Stop(milliseconds grace) {
  CHECK(pid_ > 0) << "stopping a moved-from ChildProcess";
  if (running()) {
    ::kill(pid_, SIGTERM);
    if (!Wait(grace).ok()) KillAndReap();
  }
  return *exit_status_;
}

Status ChildProcess::Signal(int signal_number) {
  if (pid_ <= 0 || exit_status_) {
    return FailedPreconditionError(fmt::format("signal {} to {}: it has already ended ({})",
                                               signal_number, command_,
                                               exit_status_ ? exit_status_->ToString() : "moved"));
  }
  if (::kill(pid_, signal_number) != 0) {
    return ErrnoToStatus(errno,
                         fmt::format("signal {} to {} (pid {})", signal_number, command_, pid_));
  }
  return OkStatus();
}

StatusOr<std::string> FindSiblingBinary(std::string_view name, std::string_view build_subdir) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) {
    return NotFoundError(
        fmt::format("looking for {}: cannot read /proc/self/exe: {}", name, error.message()));
  }
  const fs::path beside = self.parent_path() / name;
  const fs::path in_build = self.parent_path() / "../.." / build_subdir / name;
  for (const fs::path& candidate : {beside, in_build}) {
    const fs::path normal = candidate.lexically_normal();
    if (::access(normal.c_str(), X_OK) == 0 && fs::is_regular_file(normal, error)) {
      return normal.string();
    }
  }
  return NotFoundError(fmt::format("no executable {} at {} or {}", name, beside.string(),
                                   in_build.lexically_normal().string()));
}

}  // namespace fedec::testing
