#include "robot/retry_policy.h"

#include <algorithm>

namespace fedec::robot {

net::BackoffOptions UnreachableBackoff() {
  return net::BackoffOptions{};  // 0.2 s doubling to 30 s, half of it jitter.
}

net::BackoffOptions RefusedBackoff(std::chrono::nanoseconds initial_delay) {
  net::BackoffOptions options;
  options.initial_delay = initial_delay;
  options.max_delay = std::chrono::minutes(10);
  return options;
}

RetryPolicy::RetryPolicy(uint64_t seed, std::chrono::nanoseconds refused_initial_delay)
    : unreachable_(UnreachableBackoff(), seed),
      refused_(RefusedBackoff(refused_initial_delay), seed + 1) {}

std::chrono::nanoseconds RetryPolicy::NextDelay(Failure failure) {
  return failure == Failure::kRefused ? refused_.NextDelay() : unreachable_.NextDelay();
}

std::chrono::nanoseconds Pause(base::Clock* clock, std::chrono::nanoseconds delay,
                               const std::function<void()>& each_slice,
                               const std::function<bool()>& stop) {
  std::chrono::nanoseconds slept{0};
  while (slept < delay && !stop()) {
    const std::chrono::nanoseconds slice =
        std::min<std::chrono::nanoseconds>(kPauseSlice, delay - slept);
    clock->SleepFor(slice);
    slept += slice;
    each_slice();
  }
  return slept;
}

}  // namespace fedec::robot
