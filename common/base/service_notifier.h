// ServiceNotifier: a daemon's side of systemd's notify protocol (Type=notify):
// READY=1 once the daemon serves, STATUS= lines for `systemctl status`, WATCHDOG=1 pings
// from the main loop, STOPPING=1 on shutdown. It speaks through libsystemd's sd_notify
// to $NOTIFY_SOCKET; without that variable (not under systemd) every call is a no-op.
//
// The watchdog is pinged every quarter of WATCHDOG_USEC, and only from the main loop: if
// the loop wedges, the pings stop and systemd restarts the daemon, which is the point. A
// quarter, not the half systemd suggests, so that a loop which comes back within
// max_block() keeps every gap between pings within half the interval (RELIABILITY.md E3):
// pinging once half had passed made every gap half plus the loop's own latency.
//
// Thread-safety: Ready/SetStatus/Stopping may be called from any thread;
// MaybePingWatchdog from one thread (the main loop) only.
#ifndef FEDEC_COMMON_BASE_SERVICE_NOTIFIER_H_
#define FEDEC_COMMON_BASE_SERVICE_NOTIFIER_H_

#include <chrono>
#include <optional>
#include <string_view>

#include "common/base/clock.h"

namespace fedec::base {

class ServiceNotifier {
 public:
  // Reads WATCHDOG_USEC (and WATCHDOG_PID) from the environment. `clock` must outlive it.
  explicit ServiceNotifier(Clock* clock);

  void Ready(std::string_view status);
  void SetStatus(std::string_view status);
  void Stopping(std::string_view status);
  // Sends WATCHDOG=1 if a quarter of the watchdog interval has passed since the last ping.
  // Returns true when it pinged.
  bool MaybePingWatchdog();

  // The interval systemd expects pings in, if the watchdog is enabled.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return interval_; }
  // How long the main loop may block before it must call MaybePingWatchdog again
  // (a quarter of the interval; a day when the watchdog is off).
  std::chrono::milliseconds max_block() const;

 private:
  void Send(std::string_view message);

  Clock* clock_;
  std::optional<std::chrono::microseconds> interval_;
  std::chrono::nanoseconds last_ping_{0};
};

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_SERVICE_NOTIFIER_H_
