// The exact floating-point comparison audit: force-included (-include) into every test
// source of an audit build (cmake -DFEDEC_FP_AUDIT=ON), it records each EXPECT_EQ /
// ASSERT_EQ whose operands are floating-point values (scalars, vectors, Eigen matrices,
// tensors and model states) and each EXPECT_FLOAT_EQ / EXPECT_DOUBLE_EQ, with the test's
// name, the two expressions and whether the values compared were all integers (which
// rounding cannot touch), to the file named by FEDEC_FP_AUDIT_LOG. The comparison itself
// is gtest's, unchanged. tests/numerics/fp_audit.sh runs it and lists the tests to review:
// every exact comparison of a non-integer result needs a reason, written beside it, why it
// holds on every CPU and build.
//
// Thread-safety: records may come from any thread; each is one append of one line.
#ifndef FEDEC_TESTS_NUMERICS_FP_EXACT_AUDIT_H_
#define FEDEC_TESTS_NUMERICS_FP_EXACT_AUDIT_H_

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

#include "Eigen/Core"
#include "common/tensor/model_state.h"
#include "gtest/gtest.h"

namespace fedec::fp_audit {

inline bool Integral(double v) { return std::isfinite(v) && v == std::floor(v); }
inline bool Integral(const std::vector<float>& v) {
  for (float x : v) if (!Integral(x)) return false;
  return true;
}
inline bool Integral(const std::vector<double>& v) {
  for (double x : v) if (!Integral(x)) return false;
  return true;
}
template <typename Derived>
bool Integral(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) if (!Integral(double(m.derived().data()[i]))) return false;
  return true;
}
inline bool Integral(const tensor::NamedTensor& t) { return Integral(t.values); }
inline bool Integral(const tensor::ModelState& s) {
  for (const auto& t : s.tensors) if (!Integral(t)) return false;
  return true;
}

inline void Record(const char* kind, const char* lhs, const char* rhs, bool integral) {
  const char* path = std::getenv("FEDEC_FP_AUDIT_LOG");
  if (path == nullptr) return;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string line = std::string(info ? info->test_suite_name() : "?") + "." +
                     (info ? info->name() : "?") + "\t" + kind + "\t" +
                     (integral ? "integral" : "fractional") + "\t" + lhs + " == " + rhs + "\n";
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  (void)!::write(fd, line.data(), line.size());
  ::close(fd);
}

}  // namespace fedec::fp_audit

namespace testing::internal {

#define FEDEC_FP_AUDIT_EQ(T1, T2)                                                          \
  template <>                                                                              \
  inline AssertionResult CmpHelperEQ<T1, T2>(const char* lhs_expression,                   \
                                             const char* rhs_expression, const T1& lhs,    \
                                             const T2& rhs) {                              \
    ::fedec::fp_audit::Record("EQ", lhs_expression, rhs_expression,                        \
                              ::fedec::fp_audit::Integral(lhs) &&                          \
                                  ::fedec::fp_audit::Integral(rhs));                       \
    if (lhs == rhs) return AssertionSuccess();                                             \
    return CmpHelperEQFailure(lhs_expression, rhs_expression, lhs, rhs);                   \
  }

FEDEC_FP_AUDIT_EQ(float, float)
FEDEC_FP_AUDIT_EQ(double, double)
FEDEC_FP_AUDIT_EQ(float, double)
FEDEC_FP_AUDIT_EQ(double, float)
FEDEC_FP_AUDIT_EQ(std::vector<float>, std::vector<float>)
FEDEC_FP_AUDIT_EQ(std::vector<double>, std::vector<double>)
FEDEC_FP_AUDIT_EQ(Eigen::MatrixXd, Eigen::MatrixXd)
FEDEC_FP_AUDIT_EQ(Eigen::VectorXd, Eigen::VectorXd)
FEDEC_FP_AUDIT_EQ(Eigen::MatrixXf, Eigen::MatrixXf)
FEDEC_FP_AUDIT_EQ(Eigen::VectorXf, Eigen::VectorXf)
FEDEC_FP_AUDIT_EQ(::fedec::tensor::NamedTensor, ::fedec::tensor::NamedTensor)
FEDEC_FP_AUDIT_EQ(::fedec::tensor::ModelState, ::fedec::tensor::ModelState)
#undef FEDEC_FP_AUDIT_EQ

template <typename T>
AssertionResult FedecAuditedFloatingPointEq(const char* lhs_expression,
                                            const char* rhs_expression, T lhs_value,
                                            T rhs_value) {
  ::fedec::fp_audit::Record("FLOATING_EQ", lhs_expression, rhs_expression,
                            ::fedec::fp_audit::Integral(lhs_value) &&
                                ::fedec::fp_audit::Integral(rhs_value));
  const FloatingPoint<T> lhs(lhs_value), rhs(rhs_value);
  if (lhs.AlmostEquals(rhs)) return AssertionSuccess();
  ::std::stringstream lhs_ss, rhs_ss;
  lhs_ss << std::setprecision(std::numeric_limits<T>::digits10 + 2) << lhs_value;
  rhs_ss << std::setprecision(std::numeric_limits<T>::digits10 + 2) << rhs_value;
  return EqFailure(lhs_expression, rhs_expression, StringStreamToString(&lhs_ss),
                   StringStreamToString(&rhs_ss), false);
}

#define FEDEC_FP_AUDIT_NEAR_EQ(T)                                                        \
  template <>                                                                            \
  inline AssertionResult CmpHelperFloatingPointEQ<T>(const char* lhs_expression,         \
                                                     const char* rhs_expression,         \
                                                     T lhs_value, T rhs_value) {         \
    return FedecAuditedFloatingPointEq<T>(lhs_expression, rhs_expression, lhs_value,     \
                                          rhs_value);                                    \
  }
FEDEC_FP_AUDIT_NEAR_EQ(float)
FEDEC_FP_AUDIT_NEAR_EQ(double)
#undef FEDEC_FP_AUDIT_NEAR_EQ

}  // namespace testing::internal

#endif  // FEDEC_TESTS_NUMERICS_FP_EXACT_AUDIT_H_
