// StatusOr<T>: either a value of type T or a non-ok Status saying why there is none.
//
//   StatusOr<Config> config = LoadConfig(path);
//   if (!config.ok()) return config.status();
//   Use(*config);
//
// Accessing the value of a StatusOr that holds an error is a bug and CHECK-fails.
// Thread-safety: a value type, like T.
#ifndef FEDEC_COMMON_BASE_STATUSOR_H_
#define FEDEC_COMMON_BASE_STATUSOR_H_

#include <optional>
#include <type_traits>
#include <utility>

#include "common/base/check.h"
#include "common/base/status.h"

namespace fedec {

template <typename T>
class [[nodiscard]] StatusOr {
  static_assert(!std::is_same_v<std::decay_t<T>, Status>,
                "StatusOr<Status> is not allowed");

 public:
  // REQUIRES: !status.ok().
  StatusOr(const Status& status) : status_(status) {  // NOLINT: implicit by design
    CHECK(!status_.ok()) << "StatusOr constructed from an OK status";
  }
  StatusOr(Status&& status) : status_(std::move(status)) {  // NOLINT
    CHECK(!status_.ok()) << "StatusOr constructed from an OK status";
  }
  StatusOr(const T& value) : value_(value) {}        // NOLINT
  StatusOr(T&& value) : value_(std::move(value)) {}  // NOLINT
  template <typename U,
            typename = std::enable_if_t<std::is_constructible_v<T, U&&> &&
                                        !std::is_same_v<std::decay_t<U>, T> &&
                                        !std::is_same_v<std::decay_t<U>, Status> &&
                                        !std::is_same_v<std::decay_t<U>, StatusOr>>>
  StatusOr(U&& value) : value_(std::forward<U>(value)) {}  // NOLINT

  bool ok() const { return status_.ok(); }
  const Status& status() const& { return status_; }
  Status status() && { return std::move(status_); }

  const T& value() const& { CheckOk(); return *value_; }
  T& value() & { CheckOk(); return *value_; }
  T&& value() && { CheckOk(); return std::move(*value_); }

  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  template <typename U>
  T value_or(U&& fallback) const& {
    return ok() ? *value_ : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  void CheckOk() const { CHECK(ok()) << "value() of an error StatusOr: " << status_; }

  Status status_;
  std::optional<T> value_;
};

}  // namespace fedec

#define FEDEC_CONCAT_INNER(a, b) a##b
#define FEDEC_CONCAT(a, b) FEDEC_CONCAT_INNER(a, b)

// ASSIGN_OR_RETURN(lhs, expr): evaluates `expr` (a StatusOr); on error returns its status
// from the enclosing function, otherwise moves the value into `lhs`, which may be a
// declaration: ASSIGN_OR_RETURN(auto config, LoadConfig(path));
#define ASSIGN_OR_RETURN(lhs, expr) \
  FEDEC_ASSIGN_OR_RETURN_IMPL(FEDEC_CONCAT(fedec_statusor_, __LINE__), lhs, expr)

#define FEDEC_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                \
  if (!tmp.ok()) return std::move(tmp).status();    \
  lhs = std::move(tmp).value()

#endif  // FEDEC_COMMON_BASE_STATUSOR_H_
