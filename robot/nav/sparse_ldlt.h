// SparseLdlt: a symmetric sparse matrix with a fixed pattern, factored by CHOLMOD as
// P A P' = L D L' (simplicial LDL', so that symmetric quasi-definite KKT matrices, which
// have negative pivots, factor without pivoting) and solved.
//
// The pattern (the upper triangle, diagonal included) is fixed at construction; the
// values change. The first Factorize() orders the matrix (see Ordering) and computes the symbolic
// factorisation; every later Factorize() redoes only the numeric part on the same symbolic
// factor, across iterations and solves. Entries of the pattern that are zero stay in the
// pattern as explicit zeros, so callers may switch couplings off without re-analysis.
//
//   SparseLdlt kkt(n, {{0, 0}, {0, 1}, {1, 1}});
//   kkt.SetZero(); kkt.Add(0, 0, 4); kkt.Add(0, 1, 1); kkt.Add(1, 1, -2);
//   RETURN_IF_ERROR(kkt.Factorize());
//   RETURN_IF_ERROR(kkt.Solve(rhs, &x));
//
// Thread-safety: not thread-safe (CHOLMOD's workspace lives in the object). Distinct
// objects may be used from distinct threads.
#ifndef FEDEC_ROBOT_NAV_SPARSE_LDLT_H_
#define FEDEC_ROBOT_NAV_SPARSE_LDLT_H_

#include <memory>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "common/base/status.h"

namespace fedec::robot::nav {

// Fill-reducing ordering. LDL' without pivoting of a quasi-definite matrix exists for every
// ordering but is only numerically safe when no multiplier (with its tiny -delta diagonal) is
// eliminated before the primal unknowns it couples: a KKT matrix laid out stage by stage,
// primal before dual in each stage, is banded, and its natural order has no fill outside the
// band and that safe elimination order. AMD is for general matrices.
enum class Ordering { kNatural, kAmd };

class SparseLdlt {
 public:
  // `entries` are (row, col) pairs of the structural nonzeros, in either triangle and in any
  // order, duplicates allowed; the diagonal is always included. REQUIRES: n > 0 and every
  // index in [0, n).
  SparseLdlt(int n, const std::vector<std::pair<int, int>>& entries,
             Ordering ordering = Ordering::kNatural);
  ~SparseLdlt();
  SparseLdlt(const SparseLdlt&) = delete;
  SparseLdlt& operator=(const SparseLdlt&) = delete;

  int size() const { return n_; }
  int nonzeros() const { return static_cast<int>(row_index_.size()); }

  void SetZero();
  // A(row, col) += value (and its mirror). REQUIRES: (row, col) is in the pattern.
  void Add(int row, int col, double value);
  // The stored value of A(row, col), 0 off the pattern.
  double Get(int row, int col) const;

  // Numeric factorisation (plus the one-time analysis). Fails with kFailedPrecondition
  // naming the column when a pivot is zero or not finite.
  [[nodiscard]] Status Factorize();
  // Solves A x = rhs with the last factorisation. REQUIRES: Factorize() succeeded.
  [[nodiscard]] Status Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* x);

  // The matrix as a dense symmetric matrix, for tests and reference solves.
  Eigen::MatrixXd ToDense() const;

  int analyze_count() const { return analyze_count_; }
  int factorize_count() const { return factorize_count_; }

 private:
  struct Cholmod;  // CHOLMOD's common, matrix, factor and workspaces.

  int Slot(int row, int col) const;  // -1 off the pattern.

  int n_;
  std::vector<int> col_start_;  // CSC of the upper triangle, rows sorted in each column.
  std::vector<int> row_index_;
  std::unique_ptr<Cholmod> cholmod_;
  int analyze_count_ = 0;
  int factorize_count_ = 0;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_SPARSE_LDLT_H_
