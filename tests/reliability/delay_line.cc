#include "tests/reliability/delay_line.h"

#include <algorithm>

#include "common/base/check.h"

namespace fedec::reliability {

DelayLine::DelayLine(LinkDelay delay, uint64_t seed, base::Clock* clock)
    : delay_(delay), clock_(clock), random_(seed) {
  CHECK(delay.jitter.count() >= 0 && delay.jitter <= delay.mean);
}

void DelayLine::Push(std::string_view bytes) {
  if (bytes.empty()) return;
  std::uniform_int_distribution<int64_t> draw(delay_.mean.count() - delay_.jitter.count(),
                                              delay_.mean.count() + delay_.jitter.count());
  std::chrono::nanoseconds release = clock_->Now() + std::chrono::microseconds(draw(random_));
  if (!pieces_.empty()) release = std::max(release, pieces_.back().release);
  pieces_.push_back({release, std::string(bytes)});
  buffered_bytes_ += bytes.size();
}

std::string DelayLine::PopDue() {
  const std::chrono::nanoseconds now = clock_->Now();
  std::string out;
  while (!pieces_.empty() && pieces_.front().release <= now) {
    out += pieces_.front().bytes;
    buffered_bytes_ -= pieces_.front().bytes.size();
    pieces_.pop_front();
  }
  return out;
}

std::optional<std::chrono::nanoseconds> DelayLine::TimeToNext() const {
  if (pieces_.empty()) return std::nullopt;
  return std::max(std::chrono::nanoseconds(0), pieces_.front().release - clock_->Now());
}

}  // namespace fedec::reliability
