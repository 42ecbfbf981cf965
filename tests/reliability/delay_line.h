// DelayLine: one direction of a slow link for the fault proxy (RELIABILITY.md F3, latency
// 100 +- 20 ms: this kernel has no netem). Bytes pushed at time t come out at t + d, d
// drawn uniformly from [mean - jitter, mean + jitter] (whole microseconds, from a seeded
// generator, so a run is reproducible), and never before the bytes pushed ahead of them:
// the line is a FIFO, like a TCP path, so byte order is kept. A piece that follows the
// previous one within the jitter is therefore held until that one is released, and the
// delay a busy stream sees leans towards mean + jitter (netem without reordering does the
// same); an isolated piece sees exactly its drawn delay.
//
// Time comes from the Clock given (a FakeClock in tests; nothing here sleeps).
//
// Thread-safety: not thread-safe; one relay thread owns each line.
#ifndef FEDEC_TESTS_RELIABILITY_DELAY_LINE_H_
#define FEDEC_TESTS_RELIABILITY_DELAY_LINE_H_

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "common/base/clock.h"

namespace fedec::reliability {

// One-way delay: uniform in [mean - jitter, mean + jitter]. REQUIRES: 0 <= jitter <= mean.
struct LinkDelay {
  std::chrono::microseconds mean{0};
  std::chrono::microseconds jitter{0};
  bool enabled() const { return mean.count() > 0; }
};

class DelayLine {
 public:
  // `clock` must outlive the line.
  DelayLine(LinkDelay delay, uint64_t seed, base::Clock* clock);

  // Queues `bytes` (copied) for release at now + a drawn delay, but not before the bytes
  // queued ahead of them.
  void Push(std::string_view bytes);
  // Every queued byte whose release time has come, in the order pushed (empty if none).
  std::string PopDue();
  // Time from now until the next release (zero when one is due); nullopt when empty.
  std::optional<std::chrono::nanoseconds> TimeToNext() const;

  bool empty() const { return pieces_.empty(); }
  size_t buffered_bytes() const { return buffered_bytes_; }

 private:
  struct Piece {
    std::chrono::nanoseconds release;
    std::string bytes;
  };

  LinkDelay delay_;
  base::Clock* clock_;
  std::mt19937_64 random_;
  std::deque<Piece> pieces_;
  size_t buffered_bytes_ = 0;
};

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_DELAY_LINE_H_
