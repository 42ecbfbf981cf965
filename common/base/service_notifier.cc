#include "common/base/service_notifier.h"

#include <string>

#include "systemd/sd-daemon.h"

namespace fedec::base {

ServiceNotifier::ServiceNotifier(Clock* clock) : clock_(clock) {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(/*unset_environment=*/0, &usec) > 0 && usec > 0) {
    interval_ = std::chrono::microseconds(usec);
  }
  last_ping_ = clock_->Now();
}

void ServiceNotifier::Send(std::string_view message) {
  std::string text(message);
  // A failed notification is not fatal: systemd will time the start out on its own.
  sd_notify(/*unset_environment=*/0, text.c_str());
}

void ServiceNotifier::Ready(std::string_view status) {
  Send("READY=1\nSTATUS=" + std::string(status));
}

void ServiceNotifier::SetStatus(std::string_view status) {
  Send("STATUS=" + std::string(status));
}

void ServiceNotifier::Stopping(std::string_view status) {
  Send("STOPPING=1\nSTATUS=" + std::string(status));
}

bool ServiceNotifier::MaybePingWatchdog() {
  if (!interval_) return false;
  std::chrono::nanoseconds now = clock_->Now();
  if (now - last_ping_ < *interval_ / 4) return false;
  Send("WATCHDOG=1");
  last_ping_ = now;
  return true;
}

std::chrono::milliseconds ServiceNotifier::max_block() const {
  if (!interval_) return std::chrono::hours(24);
  return std::chrono::duration_cast<std::chrono::milliseconds>(*interval_ / 4);
}

}  // namespace fedec::base
