// RetryPolicy: how long fedec-robot waits before trying again, with two independent
// capped exponential backoffs with jitter (net::Backoff):
//   - kUnreachable: the server could not be reached or the connection broke. 0.2 s
//     doubling to 30 s, reset by every successful connection (RELIABILITY.md C7).
//   - kRefused: the server read the whole update and refused it (REJECTED_UPDATE: a
//     non-finite value, a norm or sample count over its limits). 10 s (the config key
//     refused_retry_initial_s, lowered by tests) doubling to 10 min,
//     reset only when an upload is accepted. A refusal repeats until something changes
//     (the model after more training, the data, the server's limits), so reconnecting
//     must not reset it; a round lasts round_deadline_s (600 s by default), so the cap
//     means about one more attempt per round. (Before, the single backoff was reset by
//     the reconnect, and a refused robot retrained and re-sent about once a second.)
// Waits go through Pause(), which sleeps on the given clock in slices of at most
// kPauseSlice, pinging the systemd watchdog (WatchdogSec=30) and returning early on
// shutdown.
//
// Thread-safety: not thread-safe; the robot's main loop owns it.
#ifndef FEDEC_ROBOT_RETRY_POLICY_H_
#define FEDEC_ROBOT_RETRY_POLICY_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>

#include "common/base/clock.h"
#include "common/net/backoff.h"

namespace fedec::robot {

enum class Failure { kUnreachable, kRefused };

inline constexpr std::chrono::seconds kPauseSlice{1};

inline constexpr std::chrono::seconds kRefusedInitialDelay{10};

net::BackoffOptions UnreachableBackoff();
// `initial_delay` is fedec-robot's refused_retry_initial_s (10 s; tests lower it).
net::BackoffOptions RefusedBackoff(std::chrono::nanoseconds initial_delay = kRefusedInitialDelay);

class RetryPolicy {
 public:
  explicit RetryPolicy(uint64_t seed = std::random_device{}(),
                       std::chrono::nanoseconds refused_initial_delay = kRefusedInitialDelay);

  // The delay before the next attempt after `failure`; advances that backoff only.
  std::chrono::nanoseconds NextDelay(Failure failure);
  void OnConnected() { unreachable_.Reset(); }
  void OnAccepted() {
    unreachable_.Reset();
    refused_.Reset();
  }
  int refusals_in_a_row() const { return refused_.attempts(); }

 private:
  net::Backoff unreachable_;
  net::Backoff refused_;
};

// Sleeps `delay` on `clock` in slices of at most kPauseSlice, calling `each_slice` after
// each (the watchdog ping) and stopping early once `stop()` is true. Returns the time
// slept.
std::chrono::nanoseconds Pause(base::Clock* clock, std::chrono::nanoseconds delay,
                               const std::function<void()>& each_slice,
                               const std::function<bool()>& stop);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_RETRY_POLICY_H_
