// ServerErrorToStatus: what an ERROR frame from the server means to the robot's loop,
// as a status: STALE_ROUND -> OUT_OF_RANGE, REJECTED_UPDATE -> INVALID_ARGUMENT,
// NOT_FOUND -> NOT_FOUND, UNAUTHENTICATED -> UNAUTHENTICATED (do not retry),
// VERSION_UNSUPPORTED -> FAILED_PRECONDITION (do not retry), anything else -> UNAVAILABLE
// (retry with backoff).
//
// Thread-safety: a pure function.
#ifndef FEDEC_ROBOT_SERVER_ERROR_H_
#define FEDEC_ROBOT_SERVER_ERROR_H_

#include "common/base/status.h"
#include "proto_bin/message.h"

namespace fedec::robot {

Status ServerErrorToStatus(const proto::Error& error);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_SERVER_ERROR_H_
