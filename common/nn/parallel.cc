#include "common/nn/parallel.h"

#include <omp.h>

#include <algorithm>

#include "common/base/check.h"

namespace fedec::nn {
namespace {
int g_threads = 1;
}  // namespace

void SetNumThreads(int threads) {
  CHECK_GE(threads, 1);
  g_threads = threads;
  omp_set_num_threads(threads);
}

int NumThreads() { return g_threads; }

void ParallelFor(int64_t n, const std::function<void(int64_t, int64_t, int)>& fn) {
  if (n <= 0) return;
  const int threads = static_cast<int>(std::min<int64_t>(g_threads, n));
  if (threads <= 1 || omp_in_parallel()) {
    fn(0, n, 0);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const int64_t begin = n * t / threads;
    const int64_t end = n * (t + 1) / threads;
    if (begin < end) fn(begin, end, t);
  }
}

}  // namespace fedec::nn
