#include "robot/server_error.h"

#include "fmt/format.h"

namespace fedec::robot {

Status ServerErrorToStatus(const proto::Error& error) {
  std::string text = fmt::format("server: {}: {}", proto::ErrorCodeName(error.code), error.text);
  switch (error.code) {
    case proto::ErrorCode::kStaleRound: return OutOfRangeError(text);
    case proto::ErrorCode::kRejectedUpdate: return InvalidArgumentError(text);
    case proto::ErrorCode::kNotFound: return NotFoundError(text);
    case proto::ErrorCode::kUnauthenticated: return UnauthenticatedError(text);
    case proto::ErrorCode::kVersionUnsupported: return FailedPreconditionError(text);
    default: return UnavailableError(text);
  }
}

}  // namespace fedec::robot
