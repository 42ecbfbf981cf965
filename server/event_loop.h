// ConnectionLoop: fedec-server's connections on one epoll event loop (Redis's ae and
// nginx's event module are the models) with a small fixed WorkerPool for the work:
//   - the loop thread (the daemon's main thread, RunOnce) accepts, reads and writes
//     non-blocking sockets, keeps every connection's deadline (connection_deadline.h:
//     the pre-authentication deadline, read and write timeouts, model-wait heartbeats)
//     in a timer heap, and never calls the Federation;
//   - a worker takes a connection with input (RobotConnection::Handle: decrypting,
//     inflating, the handshake, the Federation's upload steps with their group commit,
//     validation) and hands it back; one worker at a time per connection, so a
//     connection's messages are handled in order, and no more input is read from it
//     while a worker holds it or while its replies are unwritten (backpressure);
//   - robots waiting for their model hold no thread: when the round closes
//     (NotifyRoundClosed) they are given their models, at most max_model_sends being
//     encoded or written at once.
// Threads: the loop, worker_threads workers; none per connection. A connection that
// is idle costs its socket and its RobotConnection record.
// The connection cap (connection_cap.h) and out-of-descriptor handling (EMFILE pauses
// accepting for 100 ms instead of spinning) are as before the loop.
//
// Thread-safety: RunOnce and Stop from the loop thread only; NotifyRoundClosed from any
// thread.
#ifndef FEDEC_SERVER_EVENT_LOOP_H_
#define FEDEC_SERVER_EVENT_LOOP_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <queue>
#include <vector>

#include "common/base/clock.h"
#include "common/base/log.h"
#include "common/net/socket.h"
#include "server/connection_deadline.h"
#include "server/robot_connection.h"
#include "server/worker_pool.h"

namespace fedec::server {

struct ConnectionLoopOptions {
  DeadlineTimeouts timeouts;
  std::chrono::nanoseconds heartbeat_interval{std::chrono::seconds(5)};
  int worker_threads = 8;
  int max_model_sends = 32;
  int max_connections = 4096;
  int descriptors_at_start = 0;
  int file_slots = 0;  // Upload files open at once at most (connection_cap.h).
  int64_t latest_closed_round = 0;  // When the loop starts.
};

class ConnectionLoop {
 public:
  // `listener`, the context's members and `clock` must outlive the loop. `on_fatal`
  // is called (on the loop thread) with a DATA_LOSS a worker met.
  static StatusOr<std::unique_ptr<ConnectionLoop>> Create(
      net::Listener* listener, ProtocolContext context, ConnectionLoopOptions options,
      base::Clock* clock, std::function<void(const Status&)> on_fatal);
  ~ConnectionLoop();

  // Waits up to `max_wait` for events, then handles them and the deadlines due.
  void RunOnce(std::chrono::milliseconds max_wait);
  // The round `round` closed: robots waiting for it get their models. Thread-safe.
  void NotifyRoundClosed(int64_t round);
  // Stops the workers (letting running tasks finish) and closes every connection.
  void Stop();

  size_t connections() const { return connections_.size(); }
  int worker_threads() const { return pool_->threads(); }

 private:
  ConnectionLoop(net::Listener* listener, ProtocolContext context, ConnectionLoopOptions options,
                 base::Clock* clock, std::function<void(const Status&)> on_fatal);
  void AcceptAll();
  void OnReadable(RobotConnection& c);
  // Writes what it can; false when the connection failed (and was closed).
  bool Flush(RobotConnection& c);
  // Decides what the connection (not busy) needs next: a worker, a model send, a close,
  // and what epoll watches and when its deadline is.
  void Update(RobotConnection& c);
  void StartWorker(RobotConnection& c, bool send_model);
  void DrainWakeups();
  void OnWorkerDone(RobotConnection& c);
  void StartModelSends();
  void OnDeadlines();
  void OnDeadline(RobotConnection& c, DeadlineKind kind);
  void Watch(RobotConnection& c, uint32_t events);
  void Close(RobotConnection& c);
  RobotConnection* Find(uint64_t id);

  net::Listener* listener_;
  ProtocolContext context_;
  ConnectionLoopOptions options_;
  base::Clock* clock_;
  std::function<void(const Status&)> on_fatal_;
  base::Logger log_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: workers done, round closed.
  std::unique_ptr<WorkerPool> pool_;
  uint64_t next_id_ = 2;  // 0: the listener, 1: the eventfd.
  std::map<uint64_t, std::unique_ptr<RobotConnection>> connections_;
  bool accepting_ = true;
  std::chrono::nanoseconds resume_accepting_at_{0};
  // Deadlines: (when, connection id), the earliest first; stale entries (the
  // connection's deadline moved) are skipped when they come up.
  using Timer = std::pair<std::chrono::nanoseconds, uint64_t>;
  std::priority_queue<Timer, std::vector<Timer>, std::greater<Timer>> timers_;
  int64_t latest_closed_round_ = 0;
  std::deque<uint64_t> model_queue_;  // Waiting robots whose round closed, in order.
  int model_sends_ = 0;               // Connections holding a send slot.
  std::chrono::nanoseconds retry_sends_at_{0};

  std::mutex wake_mu_;  // Guards the two below (workers and the round thread post).
  std::vector<uint64_t> done_;
  int64_t closed_round_posted_ = 0;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_EVENT_LOOP_H_
