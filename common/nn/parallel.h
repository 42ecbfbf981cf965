// The engine's threading: OpenMP parallel loops over batch items or channels, with a
// process-wide thread count. Loops use a static schedule, so for a fixed thread count the
// work each thread does, and therefore every floating-point result, is the same on every
// run (training is deterministic given the seed and the thread count).
//
// Thread-safety: SetNumThreads is not thread-safe; call it before training. ParallelFor
// may be called from one thread at a time (nested calls run serially).
#ifndef FEDEC_COMMON_NN_PARALLEL_H_
#define FEDEC_COMMON_NN_PARALLEL_H_

#include <cstdint>
#include <functional>

namespace fedec::nn {

// REQUIRES: threads >= 1.
void SetNumThreads(int threads);
int NumThreads();

// Calls fn(begin, end, thread) on [0, n) split into contiguous, nearly equal chunks, one
// per thread (thread in [0, NumThreads())). Returns when every chunk is done.
void ParallelFor(int64_t n, const std::function<void(int64_t, int64_t, int)>& fn);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_PARALLEL_H_
