#include "server/connection_handler.h"

namespace fedec::server {

proto::ErrorCode ToWireError(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOutOfRange: return proto::ErrorCode::kStaleRound;
    case StatusCode::kInvalidArgument: return proto::ErrorCode::kRejectedUpdate;
    case StatusCode::kNotFound: return proto::ErrorCode::kNotFound;
    case StatusCode::kUnavailable:
    case StatusCode::kResourceExhausted: return proto::ErrorCode::kBusy;
    case StatusCode::kDeadlineExceeded: return proto::ErrorCode::kTimeout;
    default: return proto::ErrorCode::kInternal;
  }
}

}  // namespace fedec::server
