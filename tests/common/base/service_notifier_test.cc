#include "common/base/service_notifier.h"

#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

// A fake systemd: an AF_UNIX datagram socket named by NOTIFY_SOCKET.
class FakeNotifySocket {
 public:
  FakeNotifySocket() {
    char tmpl[] = "/tmp/fedec_notify.XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    path_ = dir_ + "/notify";
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un addr = {};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  ~FakeNotifySocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::close(fd_);
    ::unlink(path_.c_str());
    ::rmdir(dir_.c_str());
  }
  // The next datagram, or "" if none is waiting.
  std::string Receive() {
    char buffer[4096];
    ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    return n > 0 ? std::string(buffer, static_cast<size_t>(n)) : std::string();
  }

 private:
  std::string dir_, path_;
  int fd_ = -1;
};

TEST(ServiceNotifier, SendsReadyStatusAndStopping) {
  FakeNotifySocket systemd;
  FakeClock clock;
  ServiceNotifier notifier(&clock);
  notifier.Ready("serving on 127.0.0.1:7070");
  EXPECT_EQ(systemd.Receive(), "READY=1\nSTATUS=serving on 127.0.0.1:7070");
  notifier.SetStatus("round 3: 5/9 uploads");
  EXPECT_EQ(systemd.Receive(), "STATUS=round 3: 5/9 uploads");
  notifier.Stopping("stopping");
  EXPECT_EQ(systemd.Receive(), "STOPPING=1\nSTATUS=stopping");
}

TEST(ServiceNotifier, PingsTheWatchdogEveryQuarterOfItsInterval) {
  FakeNotifySocket systemd;
  ::setenv("WATCHDOG_USEC", "10000000", 1);  // 10 s.
  FakeClock clock;
  ServiceNotifier notifier(&clock);
  ASSERT_TRUE(notifier.watchdog_interval().has_value());
  EXPECT_EQ(*notifier.watchdog_interval(), seconds(10));
  EXPECT_EQ(notifier.max_block(), milliseconds(2500));
  EXPECT_FALSE(notifier.MaybePingWatchdog());
  EXPECT_EQ(systemd.Receive(), "");
  clock.Advance(milliseconds(2499));
  EXPECT_FALSE(notifier.MaybePingWatchdog());
  clock.Advance(milliseconds(1));
  EXPECT_TRUE(notifier.MaybePingWatchdog());
  EXPECT_EQ(systemd.Receive(), "WATCHDOG=1");
  EXPECT_FALSE(notifier.MaybePingWatchdog()) << "no second ping in the same quarter";
}

// A loop that blocks up to max_block() between calls keeps every gap <= interval / 2.
TEST(ServiceNotifier, ALoopHonouringMaxBlockNeverLeavesAGapOverHalfTheInterval) {
  FakeNotifySocket systemd;
  ::setenv("WATCHDOG_USEC", "10000000", 1);
  FakeClock clock;
  ServiceNotifier notifier(&clock);
  std::chrono::nanoseconds last_ping = clock.Now(), worst_gap{0};
  for (int i = 0; i < 200; ++i) {
    // The loop's work takes 0..max_block, in an uneven pattern.
    clock.Advance(notifier.max_block() * ((i * 7) % 11) / 10);
    if (notifier.MaybePingWatchdog()) {
      EXPECT_EQ(systemd.Receive(), "WATCHDOG=1");  // Drained: a full socket blocks sd_notify.
      worst_gap = std::max(worst_gap, clock.Now() - last_ping);
      last_ping = clock.Now();
    }
  }
  EXPECT_GT(worst_gap, std::chrono::nanoseconds(0));
  EXPECT_LE(worst_gap, seconds(5));
}

TEST(ServiceNotifier, WithoutSystemdEverythingIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  FakeClock clock;
  ServiceNotifier notifier(&clock);
  notifier.Ready("x");
  EXPECT_FALSE(notifier.watchdog_interval().has_value());
  clock.Advance(seconds(3600));
  EXPECT_FALSE(notifier.MaybePingWatchdog());
}

}  // namespace
}  // namespace fedec::base
