// The engine's threading: a small process-wide pool of worker threads that runs
// parallel loops over batch items or channels, with a configurable thread count.
//
// Loops are split into contiguous chunks, one per thread, the same way on every call,
// so for a fixed thread count the work each thread does, and therefore every
// floating-point result, is the same on every run (training is deterministic given the
// seed and the thread count).
//
// Idle workers spin briefly and then sleep on a futex (std::atomic::wait): on a machine
// shared with other processes, an OpenMP-style busy wait costs more than it saves: a
// spinning worker holds a core another process needs, and the barrier then waits for
// that process's time slice (docs/nn-engine.md measures PyTorch's active waiting).
//
// Thread-safety: SetNumThreads is not thread-safe; call it before training. ParallelFor
// may be called from one thread at a time; a ParallelFor inside a ParallelFor runs
// serially on the calling worker.
#ifndef FEDEC_COMMON_NN_PARALLEL_H_
#define FEDEC_COMMON_NN_PARALLEL_H_

#include <cstdint>
#include <functional>

namespace fedec::nn {

// REQUIRES: 1 <= threads <= 256. Starts or stops workers as needed.
void SetNumThreads(int threads);
int NumThreads();

// Calls fn(begin, end, thread) on [0, n) split into contiguous, nearly equal chunks, one
// per thread (thread in [0, min(NumThreads(), n))); chunk t is
// [n * t / T, n * (t + 1) / T). Returns when every chunk is done.
void ParallelFor(int64_t n, const std::function<void(int64_t, int64_t, int)>& fn);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_PARALLEL_H_
