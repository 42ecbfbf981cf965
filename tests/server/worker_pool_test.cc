#include "server/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <mutex>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

TEST(WorkerPool, RunsEveryTaskOnItsFixedThreads) {
  WorkerPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  std::atomic<int> done{0};
  std::mutex mu;
  std::vector<std::thread::id> ids;
  for (int i = 0; i < 200; ++i) {
    pool.Submit([&] {
      {
        std::lock_guard<std::mutex> lock(mu);
        ids.push_back(std::this_thread::get_id());
      }
      ++done;
    });
  }
  while (done.load() < 200) std::this_thread::yield();
  std::sort(ids.begin(), ids.end());
  EXPECT_LE(std::unique(ids.begin(), ids.end()) - ids.begin(), 3);
}

TEST(WorkerPool, StopLetsRunningTasksFinishAndDropsQueuedOnes) {
  WorkerPool pool(1);
  std::atomic<bool> release{false}, started{false};
  std::atomic<int> ran{0};
  pool.Submit([&] {
    started = true;
    while (!release.load()) std::this_thread::yield();
    ++ran;
  });
  while (!started.load()) std::this_thread::yield();
  pool.Submit([&] { ++ran; });  // Queued behind the running one.
  ASSERT_EQ(pool.queued(), 1u);
  std::thread stopper([&] { pool.Stop(); });
  while (pool.queued() != 0) std::this_thread::yield();  // Stop dropped it.
  release = true;
  stopper.join();
  EXPECT_EQ(ran.load(), 1);
  pool.Submit([&] { ++ran; });  // Ignored after Stop.
  EXPECT_EQ(ran.load(), 1);
}

}  // namespace
}  // namespace fedec::server
