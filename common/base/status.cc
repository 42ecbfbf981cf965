#include "common/base/status.h"

#include <cerrno>
#include <cstring>

namespace fedec {

std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "OK";
    case StatusCode::kCancelled: return "CANCELLED";
    case StatusCode::kUnknown: return "UNKNOWN";
    case StatusCode::kInvalidArgument: return "INVALID_ARGUMENT";
    case StatusCode::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case StatusCode::kNotFound: return "NOT_FOUND";
    case StatusCode::kAlreadyExists: return "ALREADY_EXISTS";
    case StatusCode::kPermissionDenied: return "PERMISSION_DENIED";
    case StatusCode::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case StatusCode::kFailedPrecondition: return "FAILED_PRECONDITION";
    case StatusCode::kAborted: return "ABORTED";
    case StatusCode::kOutOfRange: return "OUT_OF_RANGE";
    case StatusCode::kUnimplemented: return "UNIMPLEMENTED";
    case StatusCode::kInternal: return "INTERNAL";
    case StatusCode::kUnavailable: return "UNAVAILABLE";
    case StatusCode::kDataLoss: return "DATA_LOSS";
    case StatusCode::kUnauthenticated: return "UNAUTHENTICATED";
  }
  return "UNKNOWN_CODE";
}

Status::Status(StatusCode code, std::string_view message) {
  // An OK status never carries a message, so that ok() is a null check.
  if (code != StatusCode::kOk) {
    rep_ = std::make_unique<Rep>(Rep{code, std::string(message)});
  }
}

Status::Status(const Status& other)
    : rep_(other.rep_ ? std::make_unique<Rep>(*other.rep_) : nullptr) {}

Status& Status::operator=(const Status& other) {
  if (this != &other) {
    rep_ = other.rep_ ? std::make_unique<Rep>(*other.rep_) : nullptr;
  }
  return *this;
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  std::string out(StatusCodeName(code()));
  out += ": ";
  out += message();
  return out;
}

Status Status::WithContext(std::string_view context) const {
  if (ok()) return *this;
  std::string message(context);
  message += ": ";
  message += this->message();
  return Status(code(), message);
}

std::ostream& operator<<(std::ostream& os, const Status& status) {
  return os << status.ToString();
}

#define FEDEC_DEFINE_ERROR(Name, code_value)            \
  Status Name(std::string_view message) {               \
    return Status(StatusCode::code_value, message);     \
  }
FEDEC_DEFINE_ERROR(CancelledError, kCancelled)
FEDEC_DEFINE_ERROR(UnknownError, kUnknown)
FEDEC_DEFINE_ERROR(InvalidArgumentError, kInvalidArgument)
FEDEC_DEFINE_ERROR(DeadlineExceededError, kDeadlineExceeded)
FEDEC_DEFINE_ERROR(NotFoundError, kNotFound)
FEDEC_DEFINE_ERROR(AlreadyExistsError, kAlreadyExists)
FEDEC_DEFINE_ERROR(PermissionDeniedError, kPermissionDenied)
FEDEC_DEFINE_ERROR(ResourceExhaustedError, kResourceExhausted)
FEDEC_DEFINE_ERROR(FailedPreconditionError, kFailedPrecondition)
FEDEC_DEFINE_ERROR(AbortedError, kAborted)
FEDEC_DEFINE_ERROR(OutOfRangeError, kOutOfRange)
FEDEC_DEFINE_ERROR(UnimplementedError, kUnimplemented)
FEDEC_DEFINE_ERROR(InternalError, kInternal)
FEDEC_DEFINE_ERROR(UnavailableError, kUnavailable)
FEDEC_DEFINE_ERROR(DataLossError, kDataLoss)
FEDEC_DEFINE_ERROR(UnauthenticatedError, kUnauthenticated)
#undef FEDEC_DEFINE_ERROR

Status ErrnoToStatus(int errno_value, std::string_view what) {
  StatusCode code;
  switch (errno_value) {
    case ENOENT:
    case ENOTDIR: code = StatusCode::kNotFound; break;
    case EEXIST: code = StatusCode::kAlreadyExists; break;
    case EACCES:
    case EPERM:
    case EROFS: code = StatusCode::kPermissionDenied; break;
    case ENOSPC:
    case EDQUOT:
    case EMFILE:
    case ENFILE:
    case ENOMEM: code = StatusCode::kResourceExhausted; break;
    case EIO: code = StatusCode::kDataLoss; break;
    case EINVAL:
    case ENAMETOOLONG: code = StatusCode::kInvalidArgument; break;
    case EAGAIN:
    case EINTR:
    case ECONNREFUSED:
    case ECONNRESET:
    case ECONNABORTED:
    case EPIPE:
    case ENETUNREACH:
    case EHOSTUNREACH:
    case ENOTCONN: code = StatusCode::kUnavailable; break;
    case ETIMEDOUT: code = StatusCode::kDeadlineExceeded; break;
    default: code = StatusCode::kUnknown; break;
  }
  std::string message(what);
  message += ": ";
  message += std::strerror(errno_value);
  return Status(code, message);
}

}  // namespace fedec
