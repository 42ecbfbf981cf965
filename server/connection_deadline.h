// ConnectionDeadline: when the event loop must next look at an idle connection, and
// why, from the connection's phase and its last activity; pure, so the timing rules are
// tested on made-up times (tests/server/connection_deadline_test.cc):
//   not authenticated       accepted + handshake_timeout   -> close (slowloris, A8)
//   output not yet written  last write progress + io_timeout -> close (a slow reader)
//   waiting for its model   next heartbeat                  -> send HEARTBEAT
//   ready, nothing to write last byte read + io_timeout     -> close (a silent robot)
// A connection a worker holds (busy) has no deadline: the loop recomputes it when the
// worker hands the connection back.
//
// Thread-safety: pure functions.
#ifndef FEDEC_SERVER_CONNECTION_DEADLINE_H_
#define FEDEC_SERVER_CONNECTION_DEADLINE_H_

#include <chrono>
#include <optional>

namespace fedec::server {

enum class DeadlineKind { kHandshake, kWriteStall, kHeartbeat, kReadIdle };

struct DeadlineInputs {
  bool busy = false;
  bool authenticated = false;
  bool waiting_for_model = false;
  bool has_output = false;
  std::chrono::nanoseconds accepted_at{0};
  std::chrono::nanoseconds last_read_at{0};
  std::chrono::nanoseconds last_write_at{0};
  std::chrono::nanoseconds next_heartbeat_at{0};
};

struct DeadlineTimeouts {
  std::chrono::nanoseconds handshake{std::chrono::seconds(2)};
  std::chrono::nanoseconds io{std::chrono::seconds(30)};
};

struct Deadline {
  std::chrono::nanoseconds at{0};
  DeadlineKind kind = DeadlineKind::kReadIdle;
};

// The connection's next deadline; nullopt when it has none (busy).
std::optional<Deadline> NextDeadline(const DeadlineInputs& in, const DeadlineTimeouts& timeouts);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CONNECTION_DEADLINE_H_
