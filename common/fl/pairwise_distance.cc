#include "common/fl/pairwise_distance.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cfloat>
#include <thread>

#include "Eigen/Core"
#include "common/base/check.h"

namespace fedec::fl {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRowMap = Eigen::Map<const RowMatrix>;

// The rounding margin on a GEMM squared distance. With u = FLT_EPSILON / 2 the dot
// product of a dim-long float dot product errs by at most dim * u * |a| |b| <=
// dim * u * (|a|^2 + |b|^2) / 2, so -2 a.b errs by dim * u * (na + nb); rounding the
// centred copy moves a distance near eps by at most u * (2 eps^2 + na + nb). Twice the
// sum of both, 2 * dim * FLT_EPSILON * (na + nb + eps^2), bounds the error with room.
inline float Margin(int dim, float na, float nb, float eps2) {
  return 2.0f * static_cast<float>(dim) * FLT_EPSILON * (na + nb + eps2);
}

}  // namespace

double ExactSquaredDistance(const float* a, const float* b, int dim) {
  double sum = 0.0;
  for (int k = 0; k < dim; ++k) {
    double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
    sum += d * d;
  }
  return sum;
}

std::vector<double> ExactDistanceMatrix(const PointMatrix& points) {
  const int64_t n = points.rows;
  std::vector<double> d(static_cast<size_t>(n * n), 0.0);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = i + 1; j < n; ++j) {
      d[i * n + j] = d[j * n + i] =
          std::sqrt(ExactSquaredDistance(points.Row(i), points.Row(j), points.dim));
    }
  }
  return d;
}

void ParallelFor(int threads, int64_t items, const std::function<void(int, int64_t)>& work) {
  CHECK_GE(threads, 1);
  std::atomic<int64_t> next{0};
  auto worker = [&](int thread) {
    for (int64_t item = next.fetch_add(1); item < items; item = next.fetch_add(1)) {
      work(thread, item);
    }
  };
  const int extra = static_cast<int>(std::min<int64_t>(threads, items)) - 1;
  std::vector<std::thread> pool;
  for (int t = 1; t <= extra; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& t : pool) t.join();
}

DistanceScanner::DistanceScanner(PointMatrix points, int threads, int block_rows)
    : points_(points), threads_(threads), block_rows_(block_rows) {
  CHECK_GE(threads, 1);
  CHECK_GE(block_rows, 1);
  CHECK_GE(points.rows, 0);
  const int64_t n = points.rows;
  const int dim = points.dim;
  std::vector<double> mean(static_cast<size_t>(dim), 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const float* row = points.Row(i);
    for (int k = 0; k < dim; ++k) mean[k] += row[k];
  }
  for (double& m : mean) m /= std::max<int64_t>(n, 1);
  centred_.resize(static_cast<size_t>(n * dim));
  squared_norm_.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const float* row = points.Row(i);
    float* out = centred_.data() + i * dim;
    double norm = 0.0;
    for (int k = 0; k < dim; ++k) {
      out[k] = static_cast<float>(row[k] - mean[k]);
      norm += static_cast<double>(out[k]) * out[k];
    }
    squared_norm_[i] = static_cast<float>(norm);
  }
}

void DistanceScanner::ForEachPairWithin(double eps, const PairVisitor& visit) const {
  const int64_t n = points_.rows;
  const int dim = points_.dim;
  const int64_t blocks = (n + block_rows_ - 1) / block_rows_;
  // Block pairs (bi, bj) with bj >= bi, in row-major order.
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (int64_t bi = 0; bi < blocks; ++bi) {
    for (int64_t bj = bi; bj < blocks; ++bj) pairs.emplace_back(bi, bj);
  }
  std::vector<Eigen::MatrixXf> scratch(static_cast<size_t>(threads_));
  ParallelFor(threads_, static_cast<int64_t>(pairs.size()), [&](int thread, int64_t item) {
    const int64_t i0 = pairs[item].first * block_rows_;
    const int64_t j0 = pairs[item].second * block_rows_;
    const int64_t rows = std::min<int64_t>(block_rows_, n - i0);
    const int64_t cols = std::min<int64_t>(block_rows_, n - j0);
    ConstRowMap a(centred_.data() + i0 * dim, rows, dim);
    ConstRowMap b(centred_.data() + j0 * dim, cols, dim);
    Eigen::MatrixXf& g = scratch[thread];
    g.resize(rows, cols);
    g.noalias() = a * b.transpose();
    ScanBlock(thread, i0, j0, g.data(), rows, cols, eps, visit);
  });
}

void DistanceScanner::ScanBlock(int thread, int64_t i0, int64_t j0, const float* gram,
                                int64_t rows, int64_t cols, double eps,
                                const PairVisitor& visit) const {
  const int dim = points_.dim;
  const double eps2_exact = eps * eps;
  const float eps2 = static_cast<float>(eps2_exact);
  for (int64_t c = 0; c < cols; ++c) {
    const int64_t j = j0 + c;
    const float nb = squared_norm_[j];
    const int64_t r_end = (i0 == j0) ? c : rows;  // Only i < j inside a diagonal block.
    const float* gc = gram + c * rows;           // Column-major rows x cols.
    for (int64_t r = 0; r < r_end; ++r) {
      const int64_t i = i0 + r;
      const float na = squared_norm_[i];
      const float d2 = std::max(0.0f, na + nb - 2.0f * gc[r]);
      const float margin = Margin(dim, na, nb, eps2);
      if (d2 > eps2 + margin) continue;
      if (d2 < eps2 - margin ||
          ExactSquaredDistance(points_.Row(i), points_.Row(j), dim) <= eps2_exact) {
        visit(thread, i, j);
      }
    }
  }
}

void DistanceScanner::ForEachRowBlock(const RowBlockVisitor& visit) const {
  const int64_t n = points_.rows;
  const int dim = points_.dim;
  const int64_t blocks = (n + block_rows_ - 1) / block_rows_;
  ConstRowMap all(centred_.data(), n, dim);
  std::vector<RowMatrix> scratch(static_cast<size_t>(threads_));
  ParallelFor(threads_, blocks, [&](int thread, int64_t block) {
    const int64_t i0 = block * block_rows_;
    const int64_t rows = std::min<int64_t>(block_rows_, n - i0);
    ConstRowMap a(centred_.data() + i0 * dim, rows, dim);
    RowMatrix& d2 = scratch[thread];
    d2.resize(rows, n);
    d2.noalias() = a * all.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      const float na = squared_norm_[i0 + r];
      float* row = d2.data() + r * n;
      for (int64_t j = 0; j < n; ++j) {
        row[j] = std::max(0.0f, na + squared_norm_[j] - 2.0f * row[j]);
      }
    }
    visit(thread, i0, rows, d2.data());
  });
}

}  // namespace fedec::fl
