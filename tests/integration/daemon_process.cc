#include "tests/integration/daemon_process.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "common/base/files.h"
#include "fmt/format.h"

extern char** environ;

namespace fedec::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::string DescribeWaitStatus(int status) {
  if (WIFEXITED(status)) return fmt::format("exit code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("wait status {}", status);
}

}  // namespace

StatusOr<std::string> MakeTempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + ".XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) return ErrnoToStatus(errno, "mkdtemp " + tmpl);
  return tmpl;
}

void RemoveTree(const std::string& dir) {
  if (dir.rfind("/tmp/", 0) != 0) return;  // Never remove anything outside /tmp.
  std::string command = "rm -rf '" + dir + "'";
  int ignored = std::system(command.c_str());
  (void)ignored;
}

StatusOr<uint16_t> PickFreeLoopbackPort() {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return ErrnoToStatus(errno, "socket");
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    Status s = ErrnoToStatus(errno, "binding a probe socket on 127.0.0.1");
    ::close(fd);
    return s;
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

StatusOr<DaemonProcess> DaemonProcess::Start(const std::string& name,
                                             const std::string& binary,
                                             const std::vector<std::string>& args,
                                             const std::string& log_dir,
                                             const std::vector<std::string>& env) {
  DaemonProcess p;
  p.name_ = name;
  p.log_path_ = base::JoinPath(log_dir, name + ".log");
  p.notify_path_ = base::JoinPath(log_dir, name + ".notify");
  ::unlink(p.notify_path_.c_str());
  p.notify_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (p.notify_fd_ < 0) return ErrnoToStatus(errno, "notify socket");
  sockaddr_un addr = {};
  addr.sun_family = AF_UNIX;
  if (p.notify_path_.size() >= sizeof(addr.sun_path)) {
    return InvalidArgumentError("notify socket path too long: " + p.notify_path_);
  }
  p.notify_path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
  if (::bind(p.notify_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    return ErrnoToStatus(errno, "binding " + p.notify_path_);
  }

  std::vector<std::string> argv_text = {binary};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "NOTIFY_SOCKET=", 14) != 0) env_text.emplace_back(*e);
  }
  env_text.push_back("NOTIFY_SOCKET=" + p.notify_path_);
  env_text.insert(env_text.end(), env.begin(), env.end());
  std::vector<char*> argv, envp;
  for (auto& a : argv_text) argv.push_back(a.data());
  for (auto& e : env_text) envp.push_back(e.data());
  argv.push_back(nullptr);
  envp.push_back(nullptr);

  int log_fd = ::open(p.log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) return ErrnoToStatus(errno, "opening " + p.log_path_);
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    return ErrnoToStatus(errno, "fork");
  }
  if (pid == 0) {
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    // A test killed before its destructors run must not leave the daemon behind.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::execve(binary.c_str(), argv.data(), envp.data());
    std::fprintf(stderr, "execve %s: %s\n", binary.c_str(), std::strerror(errno));
    std::_Exit(127);
  }
  ::close(log_fd);
  p.pid_ = pid;
  return p;
}

DaemonProcess::DaemonProcess(DaemonProcess&& other) noexcept { *this = std::move(other); }

DaemonProcess& DaemonProcess::operator=(DaemonProcess&& other) noexcept {
  if (this == &other) return *this;
  name_ = std::move(other.name_);
  pid_ = std::exchange(other.pid_, -1);
  notify_fd_ = std::exchange(other.notify_fd_, -1);
  notify_path_ = std::move(other.notify_path_);
  log_path_ = std::move(other.log_path_);
  exit_status_ = other.exit_status_;
  notifications_ = std::move(other.notifications_);
  return *this;
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0 && running()) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  if (notify_fd_ >= 0) {
    ::close(notify_fd_);
    ::unlink(notify_path_.c_str());
  }
}

void DaemonProcess::DrainNotify(std::chrono::milliseconds timeout) {
  pollfd p = {notify_fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return;
  char buffer[4096];
  ssize_t n;
  while ((n = ::recv(notify_fd_, buffer, sizeof(buffer), 0)) > 0) {
    notifications_.emplace_back(buffer, static_cast<size_t>(n));
  }
}

StatusOr<std::string> DaemonProcess::WaitForNotify(const std::string& needle,
                                                   std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  size_t seen = 0;
  while (true) {
    for (; seen < notifications_.size(); ++seen) {
      if (notifications_[seen].find(needle) != std::string::npos) return notifications_[seen];
    }
    if (!running()) {
      DrainNotify(std::chrono::milliseconds(0));
      for (; seen < notifications_.size(); ++seen) {
        if (notifications_[seen].find(needle) != std::string::npos) {
          return notifications_[seen];
        }
      }
      return FailedPreconditionError(fmt::format(
          "{} exited ({}) before notifying '{}'; log tail:\n{}", name_,
          DescribeWaitStatus(*exit_status_), needle, LogTail()));
    }
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    if (left.count() <= 0) {
      return DeadlineExceededError(fmt::format("{} did not notify '{}' within {} ms; log:\n{}",
                                               name_, needle, timeout.count(), LogTail()));
    }
    DrainNotify(std::min(left, std::chrono::milliseconds(50)));
  }
}

void DaemonProcess::Signal(int signal_number) {
  if (pid_ > 0 && running()) ::kill(pid_, signal_number);
}

bool DaemonProcess::running() {
  if (exit_status_.has_value() || pid_ <= 0) return false;
  int status = 0;
  pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exit_status_ = status;
    return false;
  }
  return true;
}

StatusOr<int> DaemonProcess::WaitForExit(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (running()) {
    if (Clock::now() >= end) {
      return DeadlineExceededError(
          fmt::format("{} still running after {} ms", name_, timeout.count()));
    }
    DrainNotify(std::chrono::milliseconds(20));
  }
  DrainNotify(std::chrono::milliseconds(0));
  return *exit_status_;
}

std::string DaemonProcess::LogTail(size_t max_bytes) const {
  StatusOr<std::string> log = base::ReadFile(log_path_);
  if (!log.ok()) return "(no log: " + log.status().ToString() + ")";
  if (log->size() <= max_bytes) return *log;
  return "..." + log->substr(log->size() - max_bytes);
}

}  // namespace fedec::testing
