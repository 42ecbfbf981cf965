// CHECK: assertions for programming errors (bugs), active in every build type.
//
// A failed CHECK prints the file, line, condition and any streamed message to stderr
// and aborts. Use it for invariants the program itself guarantees; anything the outside
// world can break (input, disk, network, config) returns a Status instead.
//
//   CHECK(ptr != nullptr) << "model " << name << " has no tensor " << i;
//   CHECK_EQ(a.size(), b.size());
//
// Thread-safety: safe to use from any thread.
#ifndef FEDEC_COMMON_BASE_CHECK_H_
#define FEDEC_COMMON_BASE_CHECK_H_

#include <sstream>

namespace fedec::internal {

// Collects the message of a failed check and aborts when destroyed.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure();
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

// Lets `CHECK(c) << x` compile to a void expression in both branches of the ternary.
struct Voidify {
  void operator&(std::ostream&) {}
};

}  // namespace fedec::internal

#define CHECK(condition)                                  \
  (condition) ? (void)0                                   \
              : ::fedec::internal::Voidify() &            \
                    ::fedec::internal::CheckFailure(      \
                        __FILE__, __LINE__, #condition)   \
                        .stream()

#define FEDEC_CHECK_OP(a, op, b)                                              \
  ((a)op(b)) ? (void)0                                                        \
             : ::fedec::internal::Voidify() &                                 \
                   ::fedec::internal::CheckFailure(__FILE__, __LINE__,       \
                                                   #a " " #op " " #b)        \
                           .stream()                                          \
                       << "(" << (a) << " vs " << (b) << ") "

#define CHECK_EQ(a, b) FEDEC_CHECK_OP(a, ==, b)
#define CHECK_NE(a, b) FEDEC_CHECK_OP(a, !=, b)
#define CHECK_LT(a, b) FEDEC_CHECK_OP(a, <, b)
#define CHECK_LE(a, b) FEDEC_CHECK_OP(a, <=, b)
#define CHECK_GT(a, b) FEDEC_CHECK_OP(a, >, b)
#define CHECK_GE(a, b) FEDEC_CHECK_OP(a, >=, b)

// CHECK_OK(status): the status must be ok; a failure prints it.
#define CHECK_OK(expr)                                             \
  do {                                                             \
    const auto& fedec_check_status_ = (expr);                      \
    CHECK(fedec_check_status_.ok()) << fedec_check_status_;        \
  } while (0)

#ifdef NDEBUG
#define DCHECK(condition) \
  while (false) CHECK(condition)
#else
#define DCHECK(condition) CHECK(condition)
#endif

#endif  // FEDEC_COMMON_BASE_CHECK_H_
