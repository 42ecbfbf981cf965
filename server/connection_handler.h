// ConnectionHandler: serves one authenticated robot connection: it reads messages from a
// proto::ServerSession, hands them to the Federation and writes the replies. Policy only
// in the sense of mapping outcomes to wire errors (see Federation for their meaning);
// no state of its own beyond the connection.
//
// Thread-safety: one handler per connection thread.
#ifndef FEDEC_SERVER_CONNECTION_HANDLER_H_
#define FEDEC_SERVER_CONNECTION_HANDLER_H_

#include <atomic>
#include <chrono>

#include "common/base/log.h"
#include "proto_bin/session.h"
#include "server/federation.h"
#include "server/metrics.h"

namespace fedec::server {

// The wire error for a Federation status (OUT_OF_RANGE -> STALE_ROUND, ...).
proto::ErrorCode ToWireError(const Status& status);

struct HandlerOptions {
  // A model wait is answered with a HEARTBEAT this often, so that the robot's read
  // deadline does not expire while its round is still open.
  std::chrono::milliseconds heartbeat_interval{5000};
  // Bytes in and out are counted into it when set (after every message).
  ServerMetrics* metrics = nullptr;
};

// Serves `session` until the robot hangs up, a read times out, a protocol error, or
// `stop` is set. Returns the status that ended it (OK for a clean hang-up).
// DATA_LOSS from the federation means the daemon must stop; it is returned as is.
Status ServeConnection(proto::ServerSession& session, Federation& federation,
                       const HandlerOptions& options, const std::atomic<bool>& stop);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CONNECTION_HANDLER_H_
