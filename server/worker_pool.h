// WorkerPool: a fixed number of threads running tasks in submission order: the server's
// workers for decoding, validating and committing robots' messages. The thread count
// is set once and never grows with the fleet.
//
// Thread-safety: Submit from any thread; Stop once, from the owner.
#ifndef FEDEC_SERVER_WORKER_POOL_H_
#define FEDEC_SERVER_WORKER_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fedec::server {

class WorkerPool {
 public:
  // REQUIRES: threads >= 1.
  explicit WorkerPool(int threads);
  ~WorkerPool() { Stop(); }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Runs `task` on a worker, after the tasks submitted before it started. Ignored after
  // Stop.
  void Submit(std::function<void()> task);
  // Lets the running tasks finish, drops the queued ones and joins the threads.
  void Stop();
  int threads() const { return static_cast<int>(threads_.size()); }
  // Tasks submitted and not started.
  size_t queued() const;

 private:
  void Work();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_WORKER_POOL_H_
