// Blocked euclidean distances between the rows of a float matrix, the kernel under
// DBSCAN and the k-distance curve.
//
// Squared distances are computed block by block as ||a||^2 + ||b||^2 - 2 a.b with an
// Eigen GEMM (AVX-512 under -march=native), clamped at 0, on a copy of the points
// centred on their mean (which keeps the norms, and so the cancellation error, small).
// Memory is one centred copy of the points plus one block_rows x block_rows float block
// per thread: O(N * block), never O(N^2).
//
// ForEachPairWithin is exact: a pair whose GEMM distance lies within a rounding margin
// of eps (see pairwise_distance.cc for the bound) is recomputed from the original
// points as a sum of squared differences in double, so the decision "distance <= eps"
// is the one exact arithmetic would make, whatever the blocking.
//
// Thread-safety: a DistanceScanner is immutable after construction; its scans run
// `threads` worker threads and call the visitor concurrently from all of them, passing
// the worker index (0 .. threads-1) so that visitors can keep per-thread state.
#ifndef FEDEC_COMMON_FL_PAIRWISE_DISTANCE_H_
#define FEDEC_COMMON_FL_PAIRWISE_DISTANCE_H_

#include <cstdint>
#include <functional>
#include <vector>

namespace fedec::fl {

// A row-major rows x dim float32 matrix, viewed (not owned).
struct PointMatrix {
  const float* data = nullptr;
  int64_t rows = 0;
  int dim = 0;
  const float* Row(int64_t i) const { return data + i * dim; }
};

// sum_k (a_k - b_k)^2 in double.
double ExactSquaredDistance(const float* a, const float* b, int dim);

// The row-major rows x rows matrix of exact euclidean distances (O(rows^2 dim); for the
// small fleets the eps rules look at, not for DBSCAN's blocked passes).
std::vector<double> ExactDistanceMatrix(const PointMatrix& points);

// Called for an unordered pair i < j.
using PairVisitor = std::function<void(int thread, int64_t i, int64_t j)>;
// Called with the approximate squared distances of rows [row_begin, row_begin + rows)
// against every point: d2[r * num_points + j].
using RowBlockVisitor =
    std::function<void(int thread, int64_t row_begin, int64_t rows, const float* d2)>;

class DistanceScanner {
 public:
  // REQUIRES: points.data holds rows * dim finite values; threads >= 1; block_rows >= 1.
  // `points` must outlive the scanner.
  DistanceScanner(PointMatrix points, int threads, int block_rows = 512);

  // Visits every pair i < j with ||x_i - x_j|| <= eps (exactly, see above).
  void ForEachPairWithin(double eps, const PairVisitor& visit) const;

  // Visits every block of rows with its approximate squared distances to all points
  // (rounding error up to the margin of pairwise_distance.cc; d2[i][i] may be > 0).
  void ForEachRowBlock(const RowBlockVisitor& visit) const;

  int threads() const { return threads_; }
  int64_t rows() const { return points_.rows; }

 private:
  // Visits the pairs within eps of one block pair, given its Gram block (column-major
  // rows x cols of centred dot products).
  void ScanBlock(int thread, int64_t i0, int64_t j0, const float* gram, int64_t rows,
                 int64_t cols, double eps, const PairVisitor& visit) const;

  PointMatrix points_;
  int threads_;
  int block_rows_;
  std::vector<float> centred_;       // rows x dim, row-major.
  std::vector<float> squared_norm_;  // Of the centred rows.
};

// Runs work(thread, item) for item in [0, items) on `threads` threads (the calling
// thread is worker 0); items are handed out in increasing order, one at a time.
void ParallelFor(int threads, int64_t items, const std::function<void(int, int64_t)>& work);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_PAIRWISE_DISTANCE_H_
