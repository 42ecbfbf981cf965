#include "server/event_loop.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/base/descriptors.h"
#include "fmt/format.h"
#include "server/connection_cap.h"

namespace fedec::server {
namespace {

constexpr uint64_t kListenerId = 0;
constexpr uint64_t kWakeId = 1;
constexpr int kMaxEvents = 256;
// Bytes read from one connection per readable event: small before authentication (a
// frame may be 1 KiB then, so nothing much is buffered for a peer that is not a robot),
// then large enough for throughput, small enough to be fair to the other connections.
constexpr size_t kPreAuthReadBytes = 4096;
constexpr size_t kReadBytes = 256 * 1024;
// Input buffered while a robot waits for its model (it should be sending nothing).
constexpr size_t kMaxWaitingInputBytes = 64 * 1024;
constexpr std::chrono::milliseconds kAcceptPause{100};
constexpr std::chrono::milliseconds kSendRetry{20};

}  // namespace

ConnectionLoop::ConnectionLoop(net::Listener* listener, ProtocolContext context,
                               ConnectionLoopOptions options, base::Clock* clock,
                               std::function<void(const Status&)> on_fatal)
    : listener_(listener), context_(context), options_(options), clock_(clock),
      on_fatal_(std::move(on_fatal)), log_(base::Logger().With("component", "connections")),
      latest_closed_round_(options.latest_closed_round) {}

StatusOr<std::unique_ptr<ConnectionLoop>> ConnectionLoop::Create(
    net::Listener* listener, ProtocolContext context, ConnectionLoopOptions options,
    base::Clock* clock, std::function<void(const Status&)> on_fatal) {
  if (options.worker_threads < 1 || options.max_model_sends < 1) {
    return InvalidArgumentError(fmt::format(
        "connection loop: worker_threads {} and max_model_sends {} must be >= 1",
        options.worker_threads, options.max_model_sends));
  }
  std::unique_ptr<ConnectionLoop> loop(
      new ConnectionLoop(listener, context, options, clock, std::move(on_fatal)));
  loop->epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  if (loop->epoll_fd_ < 0) return ErrnoToStatus(errno, "epoll_create1");
  loop->wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (loop->wake_fd_ < 0) return ErrnoToStatus(errno, "eventfd");
  for (auto [fd, id] : {std::pair{listener->fd(), kListenerId}, std::pair{loop->wake_fd_, kWakeId}}) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = id;
    if (::epoll_ctl(loop->epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
      return ErrnoToStatus(errno, fmt::format("epoll_ctl ADD descriptor {}", fd));
    }
  }
  loop->pool_ = std::make_unique<WorkerPool>(options.worker_threads);
  return loop;
}

ConnectionLoop::~ConnectionLoop() {
  Stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
}

void ConnectionLoop::Stop() {
  if (pool_) pool_->Stop();
  while (!connections_.empty()) {
    RobotConnection& c = *connections_.begin()->second;
    c.busy = false;  // The workers are gone.
    Close(c);
  }
}

RobotConnection* ConnectionLoop::Find(uint64_t id) {
  auto it = connections_.find(id);
  return it == connections_.end() ? nullptr : it->second.get();
}

void ConnectionLoop::NotifyRoundClosed(int64_t round) {
  {
    std::lock_guard<std::mutex> lock(wake_mu_);
    closed_round_posted_ = std::max(closed_round_posted_, round);
  }
  const uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof(one));
}

void ConnectionLoop::RunOnce(std::chrono::milliseconds max_wait) {
  std::chrono::nanoseconds now = clock_->Now();
  std::chrono::nanoseconds wait = max_wait;
  if (!timers_.empty()) wait = std::min(wait, std::max(timers_.top().first - now, std::chrono::nanoseconds(0)));
  if (!accepting_) wait = std::min(wait, std::max(resume_accepting_at_ - now, std::chrono::nanoseconds(0)));
  if (!model_queue_.empty()) wait = std::min<std::chrono::nanoseconds>(wait, kSendRetry);
  epoll_event events[kMaxEvents];
  const int timeout_ms = static_cast<int>(
      std::chrono::ceil<std::chrono::milliseconds>(wait).count());
  const int n = ::epoll_wait(epoll_fd_, events, kMaxEvents, timeout_ms);
  for (int i = 0; i < n; ++i) {
    const uint64_t id = events[i].data.u64;
    if (id == kListenerId) {
      AcceptAll();
    } else if (id == kWakeId) {
      DrainWakeups();
    } else if (RobotConnection* c = Find(id); c != nullptr && !c->busy) {
      if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) OnReadable(*c);
      if ((c = Find(id)) != nullptr && (events[i].events & EPOLLOUT) && Flush(*c)) Update(*c);
    }
  }
  now = clock_->Now();
  if (!accepting_ && now >= resume_accepting_at_) {
    accepting_ = true;
    AcceptAll();
  }
  if (!model_queue_.empty() && now >= retry_sends_at_) StartModelSends();
  OnDeadlines();
}

void ConnectionLoop::AcceptAll() {
  for (int accepted = 0; accepting_ && accepted < kMaxEvents; ++accepted) {
    StatusOr<net::Socket> socket = listener_->Accept(std::chrono::milliseconds(0));
    if (!socket.ok()) {
      if (socket.status().code() == StatusCode::kResourceExhausted) {
        // Out of descriptors: stop watching the listener for a while instead of spinning.
        accepting_ = false;
        resume_accepting_at_ = clock_->Now() + kAcceptPause;
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listener_->fd(), nullptr);
      }
      break;
    }
    // The limit is read again each time: prlimit(1) may change it under a running server.
    const int cap = ConnectionCap(options_.max_connections, base::CurrentDescriptorLimit().soft,
                                  options_.descriptors_at_start, options_.file_slots);
    if (static_cast<int>(connections_.size()) >= cap) {
      log_.With("peer", socket->peer())
          .Warning("refused: {} connections already, the most served at once "
                   "(max_connections {}, or fewer under the descriptor limit)",
                   connections_.size(), options_.max_connections);
      continue;  // The socket closes as it goes out of scope.
    }
    const uint64_t id = next_id_++;
    auto c = std::make_unique<RobotConnection>(id, std::move(*socket), clock_->Now());
    RobotConnection& ref = *c;
    connections_[id] = std::move(c);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = id;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, ref.fd(), &ev);
    ref.epoll_events = EPOLLIN;
    Update(ref);
  }
  if (!accepting_) return;
  // Re-arm the listener after a pause (ADD fails harmlessly with EEXIST otherwise).
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = kListenerId;
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listener_->fd(), &ev);
}

void ConnectionLoop::OnReadable(RobotConnection& c) {
  const size_t budget = c.authenticated() ? kReadBytes : kPreAuthReadBytes;
  std::string& in = c.input();
  const size_t old_size = in.size();
  in.resize(old_size + budget);
  ssize_t n;
  do {
    n = ::recv(c.fd(), in.data() + old_size, budget, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  in.resize(old_size + static_cast<size_t>(std::max<ssize_t>(n, 0)));
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
  if (n < 0) {
    c.set_end_reason(fmt::format("reading from {}: {}", c.peer(), std::strerror(errno)));
    Close(c);
    return;
  }
  if (n == 0) {
    c.eof = true;
  } else {
    c.last_read_at = clock_->Now();
    c.bytes_received += static_cast<uint64_t>(n);
    if (context_.metrics) context_.metrics->AddBytes(static_cast<uint64_t>(n), 0);
  }
  Update(c);
}

bool ConnectionLoop::Flush(RobotConnection& c) {
  while (c.has_output()) {
    const std::string_view out = c.pending_output();
    const ssize_t n = ::send(c.fd(), out.data(), out.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0) {
      c.set_end_reason(fmt::format("writing to {}: {}", c.peer(), std::strerror(errno)));
      Close(c);
      return false;
    }
    c.last_write_at = clock_->Now();
    c.bytes_sent += static_cast<uint64_t>(n);
    if (context_.metrics) context_.metrics->AddBytes(0, static_cast<uint64_t>(n));
    c.Consumed(static_cast<size_t>(n));
  }
  if (c.send_slot) {  // Its model is out: the slot goes to the next waiting robot.
    c.send_slot = false;
    --model_sends_;
    if (!model_queue_.empty()) retry_sends_at_ = std::chrono::nanoseconds(0);
  }
  return true;
}

void ConnectionLoop::Update(RobotConnection& c) {
  if (c.busy) return;
  if (c.has_output() && !Flush(c)) return;
  const RobotConnection::Phase phase = c.phase();
  if (phase == RobotConnection::Phase::kClosing && !c.has_output()) return Close(c);
  if (c.eof && !c.has_output() && (c.input().empty() || phase == RobotConnection::Phase::kWaitingModel)) {
    if (c.authenticated() && c.mid_frame()) c.set_end_reason(fmt::format(
        "{} closed the connection in the middle of a frame", c.peer()));
    return Close(c);
  }
  const bool can_handle = phase != RobotConnection::Phase::kWaitingModel &&
                          phase != RobotConnection::Phase::kClosing;
  if (can_handle && !c.input().empty() && !c.has_output()) return StartWorker(c, false);
  if (phase == RobotConnection::Phase::kWaitingModel && !c.queued_for_model &&
      latest_closed_round_ > static_cast<int64_t>(c.have_round())) {
    c.queued_for_model = true;
    model_queue_.push_back(c.id());
    retry_sends_at_ = std::chrono::nanoseconds(0);
  }
  const size_t input_cap = phase == RobotConnection::Phase::kWaitingModel ? kMaxWaitingInputBytes
                                                                          : kReadBytes;
  uint32_t events = 0;
  if (!c.eof && phase != RobotConnection::Phase::kClosing && c.input().size() < input_cap &&
      !c.has_output()) {
    events |= EPOLLIN;
  }
  if (c.has_output()) events |= EPOLLOUT;
  Watch(c, events);
  DeadlineInputs d{false, c.authenticated(), phase == RobotConnection::Phase::kWaitingModel,
                   c.has_output(), c.accepted_at, c.last_read_at, c.last_write_at,
                   c.next_heartbeat_at};
  c.deadline = NextDeadline(d, options_.timeouts);
  // One heap entry per connection at a time, moved earlier only: a deadline that moved
  // later is found when the old entry comes up (OnDeadlines), so that every byte read
  // does not push an entry.
  if (c.deadline && (!c.timer_at || c.deadline->at < *c.timer_at)) {
    timers_.push({c.deadline->at, c.id()});
    c.timer_at = c.deadline->at;
  }
}

void ConnectionLoop::Watch(RobotConnection& c, uint32_t events) {
  if (events == c.epoll_events) return;
  epoll_event ev{};
  // Hang-ups are reported whatever the mask: one-shot keeps a connection watched for
  // nothing (a worker holds it) from waking the loop again and again.
  ev.events = events == 0 ? EPOLLONESHOT : events;
  ev.data.u64 = c.id();
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c.fd(), &ev);
  c.epoll_events = events;
}

void ConnectionLoop::StartWorker(RobotConnection& c, bool send_model) {
  c.busy = true;
  c.deadline.reset();
  Watch(c, 0);  // Nothing is read while a worker holds it.
  RobotConnection* conn = &c;
  pool_->Submit([this, conn, send_model] {
    if (send_model) {
      conn->SendModel(context_);
    } else {
      conn->Handle(context_);
    }
    {
      std::lock_guard<std::mutex> lock(wake_mu_);
      done_.push_back(conn->id());
    }
    const uint64_t one = 1;
    (void)!::write(wake_fd_, &one, sizeof(one));
  });
}

void ConnectionLoop::DrainWakeups() {
  uint64_t count;
  while (::read(wake_fd_, &count, sizeof(count)) > 0) {
  }
  std::vector<uint64_t> done;
  int64_t closed_round;
  {
    std::lock_guard<std::mutex> lock(wake_mu_);
    done.swap(done_);
    closed_round = closed_round_posted_;
  }
  for (uint64_t id : done) {
    if (RobotConnection* c = Find(id)) OnWorkerDone(*c);
  }
  if (closed_round > latest_closed_round_) {
    latest_closed_round_ = closed_round;
    std::vector<uint64_t> ids;
    for (const auto& [id, c] : connections_) {
      if (!c->busy && c->phase() == RobotConnection::Phase::kWaitingModel) ids.push_back(id);
    }
    for (uint64_t id : ids) {
      if (RobotConnection* c = Find(id)) Update(*c);  // Joins the model queue.
    }
  }
}

void ConnectionLoop::OnWorkerDone(RobotConnection& c) {
  c.busy = false;
  if (c.has_output()) c.last_write_at = clock_->Now();  // The write-stall clock starts now.
  if (!c.fatal().ok()) on_fatal_(c.fatal());
  if (c.authenticated() && !c.counted) {
    c.counted = true;
    if (context_.metrics) context_.metrics->ConnectionOpened();
  }
  if (c.phase() == RobotConnection::Phase::kWaitingModel) {
    if (c.send_slot) {  // The model was not to be had yet: give the slot back.
      c.send_slot = false;
      --model_sends_;
    } else {
      c.next_heartbeat_at = clock_->Now() + options_.heartbeat_interval;
    }
  }
  Update(c);
}

void ConnectionLoop::StartModelSends() {
  retry_sends_at_ = clock_->Now() + kSendRetry;
  while (model_sends_ < options_.max_model_sends && !model_queue_.empty()) {
    RobotConnection* c = Find(model_queue_.front());
    model_queue_.pop_front();
    if (c == nullptr) continue;
    c->queued_for_model = false;
    if (c->busy || c->phase() != RobotConnection::Phase::kWaitingModel) continue;
    c->send_slot = true;
    ++model_sends_;
    StartWorker(*c, /*send_model=*/true);
  }
}

void ConnectionLoop::OnDeadlines() {
  const std::chrono::nanoseconds now = clock_->Now();
  while (!timers_.empty() && timers_.top().first <= now) {
    const auto [at, id] = timers_.top();
    timers_.pop();
    RobotConnection* c = Find(id);
    if (c == nullptr || c->timer_at != at) continue;  // Replaced by an earlier entry.
    c->timer_at.reset();
    if (c->busy || !c->deadline) continue;  // Re-armed when the worker hands it back.
    if (c->deadline->at > now) {            // It moved later meanwhile.
      timers_.push({c->deadline->at, id});
      c->timer_at = c->deadline->at;
      continue;
    }
    const DeadlineKind kind = c->deadline->kind;
    c->deadline.reset();
    OnDeadline(*c, kind);
  }
}

void ConnectionLoop::OnDeadline(RobotConnection& c, DeadlineKind kind) {
  const auto io_ms = std::chrono::duration_cast<std::chrono::milliseconds>(options_.timeouts.io);
  switch (kind) {
    case DeadlineKind::kHandshake:
      // As the blocking session did: ERROR TIMEOUT (best effort), then closed at once,
      // whether or not the peer reads.
      log_.With("peer", c.peer()).Warning("refused: handshake with {}: deadline passed", c.peer());
      c.Abort(proto::ErrorCode::kTimeout, "handshake deadline passed");
      if (Flush(c)) Close(c);
      return;
    case DeadlineKind::kWriteStall:
      c.set_end_reason(fmt::format("writing to {}: no byte accepted for {} ms", c.peer(),
                                   io_ms.count()));
      return Close(c);
    case DeadlineKind::kReadIdle:
      c.set_end_reason(fmt::format("reading from {}: nothing received for {} ms", c.peer(),
                                   io_ms.count()));
      return Close(c);
    case DeadlineKind::kHeartbeat:
      // Still waiting for the round to close: keep the robot's read deadline alive.
      c.QueueHeartbeat();
      c.last_write_at = clock_->Now();
      c.next_heartbeat_at = c.last_write_at + options_.heartbeat_interval;
      return Update(c);
  }
}

void ConnectionLoop::Close(RobotConnection& c) {
  if (c.busy) return;  // Closed when the worker hands it back.
  if (c.counted && context_.metrics) context_.metrics->ConnectionClosed();
  if (c.send_slot) --model_sends_;
  if (c.authenticated() && !c.end_reason().empty()) {
    base::Logger().With("robot", c.robot_id()).Info("connection ended: {}", c.end_reason());
  }
  connections_.erase(c.id());  // Closes the socket (and with it the epoll registration).
}

}  // namespace fedec::server
