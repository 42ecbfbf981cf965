// ConnectionHandler: how the Federation's outcomes reach a robot: the wire error for
// each status code (see Federation for their meaning). The connection itself, its
// protocol state and its messages, is RobotConnection (robot_connection.h), served by
// the event loop (event_loop.h).
//
// Thread-safety: pure functions.
#ifndef FEDEC_SERVER_CONNECTION_HANDLER_H_
#define FEDEC_SERVER_CONNECTION_HANDLER_H_

#include "common/base/status.h"
#include "proto_bin/frame.h"

namespace fedec::server {

// The wire error for a Federation status (OUT_OF_RANGE -> STALE_ROUND, ...).
proto::ErrorCode ToWireError(const Status& status);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CONNECTION_HANDLER_H_
