#include "common/base/shutdown.h"

#include <signal.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

#include "common/base/check.h"

namespace fedec::base {
namespace {

std::atomic<bool> g_requested{false};
std::atomic<int> g_event_fd{-1};

void OnSignal(int) {
  // Only async-signal-safe work here: an atomic store and a write(2).
  g_requested.store(true);
  int fd = g_event_fd.load();
  if (fd >= 0) {
    uint64_t one = 1;
    ssize_t ignored = ::write(fd, &one, sizeof(one));
    (void)ignored;
  }
}

}  // namespace

Status InstallShutdownHandlers() {
  if (g_event_fd.load() < 0) {
    int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd < 0) return ErrnoToStatus(errno, "creating the shutdown eventfd");
    g_event_fd.store(fd);
  }
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGTERM, SIGINT}) {
    if (::sigaction(sig, &action, nullptr) != 0) {
      return ErrnoToStatus(errno, "installing the shutdown signal handler");
    }
  }
  struct sigaction ignore = {};
  ignore.sa_handler = SIG_IGN;
  if (::sigaction(SIGPIPE, &ignore, nullptr) != 0) {
    return ErrnoToStatus(errno, "ignoring SIGPIPE");
  }
  return OkStatus();
}

bool ShutdownRequested() { return g_requested.load(); }

int ShutdownEventFd() {
  int fd = g_event_fd.load();
  CHECK_GE(fd, 0) << "ShutdownEventFd before InstallShutdownHandlers";
  return fd;
}

void RequestShutdown() { OnSignal(0); }

}  // namespace fedec::base
