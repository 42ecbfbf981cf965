// Status: the outcome of an operation that can fail because of the outside world
// (network, disk, peer input, configuration).
//
// The codes and their retry guidance follow Abseil's canonical codes:
//   kUnavailable        transient; retry with backoff.
//   kDeadlineExceeded   the deadline passed; retrying may help.
//   kInvalidArgument    the input is bad; retrying the same input never helps.
//   kFailedPrecondition the system is not in a state for this; fix the state first.
//   kDataLoss           unrecoverable corruption or a failed fsync; stop.
// A Status holds a code and a message; the message names what was being done and the
// offending value. Ok statuses carry no message and no allocation.
//
// Thread-safety: a Status is a value; distinct objects may be used from distinct threads.
#ifndef FEDEC_COMMON_BASE_STATUS_H_
#define FEDEC_COMMON_BASE_STATUS_H_

#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace fedec {

enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
  kUnauthenticated = 16,
};

// The Abseil spelling of a code, e.g. "INVALID_ARGUMENT".
std::string_view StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  Status(StatusCode code, std::string_view message);

  Status(const Status& other);
  Status& operator=(const Status& other);
  Status(Status&&) noexcept = default;
  Status& operator=(Status&&) noexcept = default;

  bool ok() const { return rep_ == nullptr; }
  StatusCode code() const { return rep_ ? rep_->code : StatusCode::kOk; }
  std::string_view message() const {
    return rep_ ? std::string_view(rep_->message) : std::string_view();
  }

  // "OK" or "INVALID_ARGUMENT: <message>".
  std::string ToString() const;

  // Returns a status with the same code and "<context>: <message>": how a caller says
  // what it was doing when a callee failed.
  Status WithContext(std::string_view context) const;

  // Explicitly discards a status that the caller has decided not to handle.
  void IgnoreError() const {}

  friend bool operator==(const Status& a, const Status& b) {
    return a.code() == b.code() && a.message() == b.message();
  }

 private:
  struct Rep {
    StatusCode code;
    std::string message;
  };
  std::unique_ptr<Rep> rep_;
};

inline Status OkStatus() { return Status(); }

std::ostream& operator<<(std::ostream& os, const Status& status);

Status CancelledError(std::string_view message);
Status UnknownError(std::string_view message);
Status InvalidArgumentError(std::string_view message);
Status DeadlineExceededError(std::string_view message);
Status NotFoundError(std::string_view message);
Status AlreadyExistsError(std::string_view message);
Status PermissionDeniedError(std::string_view message);
Status ResourceExhaustedError(std::string_view message);
Status FailedPreconditionError(std::string_view message);
Status AbortedError(std::string_view message);
Status OutOfRangeError(std::string_view message);
Status UnimplementedError(std::string_view message);
Status InternalError(std::string_view message);
Status UnavailableError(std::string_view message);
Status DataLossError(std::string_view message);
Status UnauthenticatedError(std::string_view message);

// A status for a failed system call: the code follows errno (ENOENT -> kNotFound,
// ENOSPC -> kResourceExhausted, EIO -> kDataLoss, ...) and the message is
// "<what>: <strerror(errno_value)>".
Status ErrnoToStatus(int errno_value, std::string_view what);

}  // namespace fedec

// Returns from the enclosing function if `expr` (a Status) is not ok.
#define RETURN_IF_ERROR(expr)                         \
  do {                                                \
    ::fedec::Status fedec_status_ = (expr);           \
    if (!fedec_status_.ok()) return fedec_status_;    \
  } while (0)

#endif  // FEDEC_COMMON_BASE_STATUS_H_
