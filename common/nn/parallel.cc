#include "common/nn/parallel.h"

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "common/base/check.h"

namespace fedec::nn {
namespace {

constexpr int kSpinIterations = 4000;

// The spin-wait hint of the CPU (x86 PAUSE, ARM YIELD); elsewhere a plain spin.
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
  asm volatile("yield" ::: "memory");
#endif
}

thread_local bool t_in_parallel = false;

class Pool {
 public:
  ~Pool() { Resize(1); }

  int threads() const { return threads_; }

  void Resize(int threads) {
    if (threads == threads_) return;
    Stop();
    threads_ = threads;
    // Workers start from the current generation: a Run right after Resize must wake them
    // even if they have not started yet.
    const uint64_t start = generation_.load(std::memory_order_acquire);
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t, start] { Work(t, start); });
  }

  void Run(int64_t n, int used, const std::function<void(int64_t, int64_t, int)>* fn) {
    n_ = n;
    used_ = used;
    fn_ = fn;
    pending_.store(used - 1, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    RunChunk(0);
    for (int i = 0; i < kSpinIterations && pending_.load(std::memory_order_acquire) != 0; ++i) {
      CpuRelax();
    }
    for (int p = pending_.load(std::memory_order_acquire); p != 0;
         p = pending_.load(std::memory_order_acquire)) {
      pending_.wait(p, std::memory_order_acquire);
    }
  }

 private:
  void RunChunk(int t) {
    const int64_t begin = n_ * t / used_, end = n_ * (t + 1) / used_;
    t_in_parallel = true;
    if (begin < end) (*fn_)(begin, end, t);
    t_in_parallel = false;
  }

  void Work(int t, uint64_t seen) {
    while (true) {
      uint64_t g = generation_.load(std::memory_order_acquire);
      for (int i = 0; i < kSpinIterations && g == seen; ++i) {
        CpuRelax();
        g = generation_.load(std::memory_order_acquire);
      }
      while (g == seen) {
        generation_.wait(seen, std::memory_order_acquire);
        g = generation_.load(std::memory_order_acquire);
      }
      seen = g;
      if (stop_.load(std::memory_order_acquire)) return;
      if (t < used_) {
        RunChunk(t);
        if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
      }
    }
  }

  void Stop() {
    if (workers_.empty()) return;
    stop_.store(true, std::memory_order_release);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (std::thread& w : workers_) w.join();
    workers_.clear();
    stop_.store(false, std::memory_order_release);
  }

  int threads_ = 1;
  std::vector<std::thread> workers_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  // Written by the caller before the generation bump (release), read by workers after
  // (acquire).
  int64_t n_ = 0;
  int used_ = 1;
  const std::function<void(int64_t, int64_t, int)>* fn_ = nullptr;
};

Pool& GlobalPool() {
  static Pool* pool = new Pool();  // Never destroyed: workers may outlive static dtors.
  return *pool;
}

}  // namespace

void SetNumThreads(int threads) {
  CHECK(threads >= 1 && threads <= 256) << "threads " << threads;
  GlobalPool().Resize(threads);
}

int NumThreads() { return GlobalPool().threads(); }

void ParallelFor(int64_t n, const std::function<void(int64_t, int64_t, int)>& fn) {
  if (n <= 0) return;
  const int used = static_cast<int>(std::min<int64_t>(NumThreads(), n));
  if (used <= 1 || t_in_parallel) {
    fn(0, n, 0);
    return;
  }
  GlobalPool().Run(n, used, &fn);
}

}  // namespace fedec::nn
