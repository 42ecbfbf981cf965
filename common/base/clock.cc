#include "common/base/clock.h"

#include <thread>

#include "common/base/check.h"

namespace fedec::base {

Clock* Clock::Real() {
  static RealClock* clock = new RealClock();  // Never destroyed: usable at exit.
  return clock;
}

std::chrono::nanoseconds RealClock::Now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::steady_clock::now().time_since_epoch());
}

int64_t RealClock::WallUnixMs() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void RealClock::SleepFor(std::chrono::nanoseconds duration) {
  if (duration.count() > 0) std::this_thread::sleep_for(duration);
}

int64_t FakeClock::WallUnixMs() const {
  return wall_offset_ms_ + (now_ns_.load(std::memory_order_acquire) - start_ns_) / 1'000'000;
}

void FakeClock::Advance(std::chrono::nanoseconds duration) {
  CHECK_GE(duration.count(), 0) << "a FakeClock cannot go backwards";
  now_ns_.fetch_add(duration.count(), std::memory_order_acq_rel);
}

void FakeClock::SleepFor(std::chrono::nanoseconds duration) {
  if (duration.count() <= 0) return;
  slept_ns_.fetch_add(duration.count(), std::memory_order_acq_rel);
  Advance(duration);
}

}  // namespace fedec::base
