#include "tests/support/daemon_process.h"

#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

using Clock = std::chrono::steady_clock;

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

  testing::ChildOptions options;
  options.argv = {binary};
  options.argv.insert(options.argv.end(), args.begin(), args.end());
  options.env = {"NOTIFY_SOCKET=" + p.notify_path_};  // First: it wins over one in `env`.
  options.env.insert(options.env.end(), env.begin(), env.end());
  options.stdout_to = testing::ChildOutput::AppendToFile(p.log_path_);
  options.stderr_to = testing::ChildOutput::LikeStdout();
  options.death_signal = SIGKILL;
  ASSIGN_OR_RETURN(testing::ChildProcess child, testing::ChildProcess::Start(std::move(options)));
  p.child_.emplace(std::move(child));
  return p;
}

DaemonProcess::DaemonProcess(DaemonProcess&& other) noexcept { *this = std::move(other); }

DaemonProcess& DaemonProcess::operator=(DaemonProcess&& other) noexcept {
  if (this == &other) return *this;
  CloseNotify();
  name_ = std::move(other.name_);
  child_ = std::exchange(other.child_, std::nullopt);
  notify_fd_ = std::exchange(other.notify_fd_, -1);
  notify_path_ = std::move(other.notify_path_);
  log_path_ = std::move(other.log_path_);
  notifications_ = std::move(other.notifications_);
  return *this;
}

DaemonProcess::~DaemonProcess() { CloseNotify(); }  // child_ kills a daemon still running.

void DaemonProcess::CloseNotify() {
  if (notify_fd_ < 0) return;
  ::close(notify_fd_);
  ::unlink(notify_path_.c_str());
  notify_fd_ = -1;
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

std::optional<std::string> DaemonProcess::FindNotification(const std::string& needle,
                                                           size_t* seen) const {
  for (; *seen < notifications_.size(); ++*seen) {
    if (notifications_[*seen].find(needle) != std::string::npos) return notifications_[*seen];
  }
  return std::nullopt;
}

StatusOr<std::string> DaemonProcess::WaitForNotify(const std::string& needle,
                                                   std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  size_t seen = 0;
  while (true) {
    if (auto found = FindNotification(needle, &seen)) return *found;
    if (!running()) {
      DrainNotify(std::chrono::milliseconds(0));
      if (auto found = FindNotification(needle, &seen)) return *found;
      return FailedPreconditionError(
          fmt::format("{} exited ({}) before notifying '{}'; log tail:\n{}", name_,
                      child_->exit_status()->ToString(), needle, LogTail()));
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
  if (running()) child_->Signal(signal_number).IgnoreError();
}

bool DaemonProcess::running() { return child_ && child_->running(); }

StatusOr<int> DaemonProcess::WaitForExit(std::chrono::milliseconds timeout) {
  if (!child_) return FailedPreconditionError(name_ + ": no process (moved from)");
  const auto end = Clock::now() + timeout;
  while (true) {
    // Short waits, so that notify messages sent meanwhile are read as they come.
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    StatusOr<testing::ExitStatus> status =
        child_->Wait(std::clamp(left, std::chrono::milliseconds(0), std::chrono::milliseconds(20)));
    DrainNotify(std::chrono::milliseconds(0));
    if (status.ok()) return status->wait_status();
    if (Clock::now() >= end) {
      return DeadlineExceededError(
          fmt::format("{} still running after {} ms", name_, timeout.count()));
    }
  }
}

std::string DaemonProcess::LogTail(size_t max_bytes) const {
  StatusOr<std::string> log = base::ReadFile(log_path_);
  if (!log.ok()) return "(no log: " + log.status().ToString() + ")";
  if (log->size() <= max_bytes) return *log;
  return "..." + log->substr(log->size() - max_bytes);
}

}  // namespace fedec::testing
