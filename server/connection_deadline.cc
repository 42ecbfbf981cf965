#include "server/connection_deadline.h"

#include <algorithm>

namespace fedec::server {

std::optional<Deadline> NextDeadline(const DeadlineInputs& in, const DeadlineTimeouts& t) {
  if (in.busy) return std::nullopt;
  if (!in.authenticated) {
    // The handshake deadline holds whatever else happens: a peer that neither finishes
    // nor reads is closed at it.
    Deadline d{in.accepted_at + t.handshake, DeadlineKind::kHandshake};
    if (in.has_output) d.at = std::min(d.at, in.last_write_at + t.io);
    return d;
  }
  if (in.has_output) return Deadline{in.last_write_at + t.io, DeadlineKind::kWriteStall};
  if (in.waiting_for_model) return Deadline{in.next_heartbeat_at, DeadlineKind::kHeartbeat};
  return Deadline{in.last_read_at + t.io, DeadlineKind::kReadIdle};
}

}  // namespace fedec::server
