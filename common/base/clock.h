// Clock: the source of time for everything time-dependent (throttles, backoff, deadlines,
// rounds), so that tests can drive time with a FakeClock instead of sleeping.
//
// Now() is monotonic (steady); WallUnixMs() is calendar time for logs and records only.
//
// Thread-safety: every method of RealClock and FakeClock may be called concurrently.
#ifndef FEDEC_COMMON_BASE_CLOCK_H_
#define FEDEC_COMMON_BASE_CLOCK_H_

#include <atomic>
#include <chrono>
#include <cstdint>

namespace fedec::base {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic time since an arbitrary epoch.
  virtual std::chrono::nanoseconds Now() const = 0;
  // Milliseconds since the Unix epoch.
  virtual int64_t WallUnixMs() const = 0;
  // Blocks the caller for `duration` of this clock's time (a FakeClock just advances).
  virtual void SleepFor(std::chrono::nanoseconds duration) = 0;

  // The process-wide real clock. Never null; lives forever.
  static Clock* Real();
};

class RealClock final : public Clock {
 public:
  std::chrono::nanoseconds Now() const override;
  int64_t WallUnixMs() const override;
  void SleepFor(std::chrono::nanoseconds duration) override;
};

// A clock that moves only when told to. SleepFor advances it by the duration, so code
// that sleeps runs instantly and deterministically in tests.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::chrono::nanoseconds start = std::chrono::seconds(1000),
                     int64_t wall_start_unix_ms = 1'700'000'000'000)
      : now_ns_(start.count()), wall_offset_ms_(wall_start_unix_ms) {}

  std::chrono::nanoseconds Now() const override {
    return std::chrono::nanoseconds(now_ns_.load(std::memory_order_acquire));
  }
  int64_t WallUnixMs() const override;
  void SleepFor(std::chrono::nanoseconds duration) override;

  // REQUIRES: duration >= 0 (time never goes backwards).
  void Advance(std::chrono::nanoseconds duration);
  // Total time slept through SleepFor, for tests that check how long code waited.
  std::chrono::nanoseconds total_slept() const {
    return std::chrono::nanoseconds(slept_ns_.load(std::memory_order_acquire));
  }

 private:
  std::atomic<int64_t> now_ns_;
  std::atomic<int64_t> slept_ns_{0};
  const int64_t start_ns_ = now_ns_.load();
  const int64_t wall_offset_ms_;
};

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_CLOCK_H_
