#include "robot/nav/sparse_ldlt.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "cholmod.h"
#include "common/base/check.h"

namespace fedec::robot::nav {

struct SparseLdlt::Cholmod {
  cholmod_common common;
  cholmod_sparse* matrix = nullptr;
  cholmod_factor* factor = nullptr;
  cholmod_dense* rhs = nullptr;
  cholmod_dense* solution = nullptr;
  cholmod_dense* work_y = nullptr;  // cholmod_solve2's reusable workspaces.
  cholmod_dense* work_e = nullptr;
};

SparseLdlt::SparseLdlt(int n, const std::vector<std::pair<int, int>>& entries, Ordering ordering)
    : n_(n), cholmod_(std::make_unique<Cholmod>()) {
  CHECK_GT(n, 0);
  std::vector<std::vector<int>> rows_of_col(n);
  for (int j = 0; j < n; ++j) rows_of_col[j].push_back(j);
  for (auto [r, c] : entries) {
    CHECK(r >= 0 && r < n && c >= 0 && c < n) << "entry (" << r << ", " << c << ")";
    if (r > c) std::swap(r, c);
    rows_of_col[c].push_back(r);
  }
  col_start_.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    auto& rows = rows_of_col[j];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    row_index_.insert(row_index_.end(), rows.begin(), rows.end());
    col_start_[j + 1] = static_cast<int>(row_index_.size());
  }

  cholmod_common& c = cholmod_->common;
  cholmod_start(&c);
  c.supernodal = CHOLMOD_SIMPLICIAL;  // LDL' with negative pivots; no BLAS, one core.
  c.final_ll = 0;
  c.print = 0;  // Failures come back as Status, not as text on stderr.
  c.error_handler = nullptr;
  c.nmethods = 1;
  c.method[0].ordering = ordering == Ordering::kNatural ? CHOLMOD_NATURAL : CHOLMOD_AMD;
  c.postorder = ordering == Ordering::kNatural ? 0 : 1;
  cholmod_->matrix = cholmod_allocate_sparse(n, n, row_index_.size(), /*sorted=*/1,
                                             /*packed=*/1, /*stype=*/1, CHOLMOD_REAL, &c);
  CHECK(cholmod_->matrix != nullptr) << "cholmod_allocate_sparse n=" << n;
  std::copy(col_start_.begin(), col_start_.end(), static_cast<int*>(cholmod_->matrix->p));
  std::copy(row_index_.begin(), row_index_.end(), static_cast<int*>(cholmod_->matrix->i));
  cholmod_->rhs = cholmod_zeros(n, 1, CHOLMOD_REAL, &c);
  CHECK(cholmod_->rhs != nullptr);
  SetZero();
}

SparseLdlt::~SparseLdlt() {
  cholmod_common& c = cholmod_->common;
  cholmod_free_dense(&cholmod_->work_e, &c);
  cholmod_free_dense(&cholmod_->work_y, &c);
  cholmod_free_dense(&cholmod_->solution, &c);
  cholmod_free_dense(&cholmod_->rhs, &c);
  cholmod_free_factor(&cholmod_->factor, &c);
  cholmod_free_sparse(&cholmod_->matrix, &c);
  cholmod_finish(&c);
}

int SparseLdlt::Slot(int row, int col) const {
  if (row > col) std::swap(row, col);
  if (row < 0 || col >= n_) return -1;
  const auto begin = row_index_.begin() + col_start_[col];
  const auto end = row_index_.begin() + col_start_[col + 1];
  const auto it = std::lower_bound(begin, end, row);
  if (it == end || *it != row) return -1;
  return static_cast<int>(it - row_index_.begin());
}

void SparseLdlt::SetZero() {
  double* x = static_cast<double*>(cholmod_->matrix->x);
  std::fill(x, x + row_index_.size(), 0.0);
}

void SparseLdlt::Add(int row, int col, double value) {
  const int slot = Slot(row, col);
  CHECK_GE(slot, 0) << "entry (" << row << ", " << col << ") is not in the pattern";
  static_cast<double*>(cholmod_->matrix->x)[slot] += value;
}

double SparseLdlt::Get(int row, int col) const {
  const int slot = Slot(row, col);
  return slot < 0 ? 0.0 : static_cast<const double*>(cholmod_->matrix->x)[slot];
}

Status SparseLdlt::Factorize() {
  cholmod_common& c = cholmod_->common;
  if (cholmod_->factor == nullptr) {
    cholmod_->factor = cholmod_analyze(cholmod_->matrix, &c);
    if (cholmod_->factor == nullptr) {
      return InternalError("cholmod_analyze of a " + std::to_string(n_) + "x" + std::to_string(n_) +
                           " matrix failed, status " + std::to_string(c.status));
    }
    ++analyze_count_;
  }
  const int ok = cholmod_factorize(cholmod_->matrix, cholmod_->factor, &c);
  ++factorize_count_;
  if (!ok || c.status != CHOLMOD_OK) {
    return FailedPreconditionError("cholmod_factorize: zero or non-finite pivot at column " +
                                   std::to_string(cholmod_->factor->minor) + " of " +
                                   std::to_string(n_) + " (status " + std::to_string(c.status) +
                                   ")");
  }
  return OkStatus();
}

Status SparseLdlt::Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* x) {
  CHECK(x != nullptr);
  CHECK_EQ(rhs.size(), n_);
  CHECK(cholmod_->factor != nullptr && factorize_count_ > 0) << "Solve before Factorize";
  std::copy(rhs.data(), rhs.data() + n_, static_cast<double*>(cholmod_->rhs->x));
  const int ok =
      cholmod_solve2(CHOLMOD_A, cholmod_->factor, cholmod_->rhs, nullptr, &cholmod_->solution,
                     nullptr, &cholmod_->work_y, &cholmod_->work_e, &cholmod_->common);
  if (!ok)
    return InternalError("cholmod_solve2 failed, status " +
                         std::to_string(cholmod_->common.status));
  const double* out = static_cast<const double*>(cholmod_->solution->x);
  x->resize(n_);
  std::copy(out, out + n_, x->data());
  if (!x->allFinite()) return FailedPreconditionError("cholmod_solve2: non-finite solution");
  return OkStatus();
}

Eigen::MatrixXd SparseLdlt::ToDense() const {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n_, n_);
  const double* x = static_cast<const double*>(cholmod_->matrix->x);
  for (int col = 0; col < n_; ++col) {
    for (int k = col_start_[col]; k < col_start_[col + 1]; ++k) {
      dense(row_index_[k], col) = x[k];
      dense(col, row_index_[k]) = x[k];
    }
  }
  return dense;
}

}  // namespace fedec::robot::nav
