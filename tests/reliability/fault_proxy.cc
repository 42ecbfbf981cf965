#include "tests/reliability/fault_proxy.h"

#include <poll.h>
#include <sys/socket.h>

#include <optional>
#include <vector>

#include "common/base/clock.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

// Closes with RST instead of FIN.
void Reset(net::Socket& s) {
  if (!s.is_open()) return;
  linger l{1, 0};
  ::setsockopt(s.fd(), SOL_SOCKET, SO_LINGER, &l, sizeof(l));
  s.Close();
}

// One direction of a relayed connection: bytes read from `from` go to `to`, through the
// delay line when the plan delays this direction.
struct Direction {
  net::Socket* from;
  net::Socket* to;
  DelayLine line;
  bool delayed;
  int64_t count = 0;  // Bytes read from `from`.
  bool eof = false;   // `from` ended; passed on to `to` once the line is empty.

  bool Send(std::string_view bytes) {
    if (delayed) {
      line.Push(bytes);
      return true;
    }
    return to->WriteAll(bytes, milliseconds(5000)).ok();
  }
  // Writes what the line releases now; half-closes `to` after the last byte of an ended
  // stream. False when `to` cannot take it.
  bool Flush() {
    if (delayed) {
      const std::string due = line.PopDue();
      if (!due.empty() && !to->WriteAll(due, milliseconds(5000)).ok()) return false;
    }
    if (Ended()) to->ShutdownWrite();
    return true;
  }
  bool Ended() const { return eof && line.empty(); }
  bool Readable() const { return !eof && line.buffered_bytes() < FaultProxy::kMaxDelayedBytes; }
};

// Waits up to 50 ms, or until the next delayed release, for a direction with bytes to read;
// the robot's side first. Null when none is ready.
Direction* WaitReadable(Direction& up, Direction& down) {
  std::chrono::nanoseconds wait = milliseconds(50);
  for (const Direction* d : {&up, &down}) {
    if (std::optional<std::chrono::nanoseconds> next = d->line.TimeToNext()) {
      wait = std::min(wait, *next);
    }
  }
  pollfd fds[2];
  Direction* directions[2];
  nfds_t count = 0;
  for (Direction* d : {&up, &down}) {
    if (!d->Readable()) continue;
    fds[count] = {d->from->fd(), POLLIN, 0};
    directions[count++] = d;
  }
  const timespec timeout{static_cast<time_t>(wait.count() / 1'000'000'000),
                         static_cast<long>(wait.count() % 1'000'000'000)};
  if (::ppoll(fds, count, &timeout, nullptr) <= 0) return nullptr;
  for (nfds_t i = 0; i < count; ++i) {
    if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) return directions[i];
  }
  return nullptr;
}

}  // namespace

StatusOr<std::unique_ptr<FaultProxy>> FaultProxy::Start(const base::HostPort& upstream,
                                                        const std::string& listen_host) {
  std::unique_ptr<FaultProxy> p(new FaultProxy(upstream, listen_host));
  ASSIGN_OR_RETURN(p->listener_, net::Listener::Bind({listen_host, 0}));
  p->accept_thread_ = std::thread([raw = p.get()] { raw->AcceptLoop(); });
  return p;
}

FaultProxy::~FaultProxy() {
  stop_ = true;
  if (accept_thread_.joinable()) accept_thread_.join();
  std::lock_guard<std::mutex> lock(mu_);
  for (std::thread& t : relays_) t.join();
}

void FaultProxy::Queue(const FaultPlan& plan) {
  std::lock_guard<std::mutex> lock(mu_);
  plans_.push_back(plan);
}

void FaultProxy::SetDefaultPlan(const FaultPlan& plan) {
  std::lock_guard<std::mutex> lock(mu_);
  default_plan_ = plan;
}

void FaultProxy::AcceptLoop() {
  while (!stop_.load()) {
    StatusOr<net::Socket> client = listener_.Accept(milliseconds(50));
    if (!client.ok()) continue;
    std::lock_guard<std::mutex> lock(mu_);
    FaultPlan plan = default_plan_;
    if (!plans_.empty()) {
      plan = plans_.front();
      plans_.pop_front();
    }
    relays_.emplace_back([this, c = std::move(*client), plan]() mutable {
      Relay(std::move(c), plan);
    });
  }
}

void FaultProxy::Relay(net::Socket client, FaultPlan plan) {
  StatusOr<net::Socket> server = net::Socket::Connect(upstream_, milliseconds(3000));
  if (!server.ok()) return;
  base::Clock* clock = base::Clock::Real();
  Direction up{&client, &*server, DelayLine(plan.up_delay, plan.delay_seed, clock),
               plan.up_delay.enabled()};
  Direction down{&*server, &client, DelayLine(plan.down_delay, plan.delay_seed + 1, clock),
                 plan.down_delay.enabled()};
  bool stalled = false;
  char buffer[16384];
  auto reached = [](int64_t at, int64_t count) { return at >= 0 && count >= at; };
  while (!stop_.load() && client.is_open() && server->is_open()) {
    if (reached(plan.reset_after_up, up.count)) {
      ++faults_;
      Reset(client);
      Reset(*server);
      break;
    }
    if (!stalled && reached(plan.stall_after_up, up.count)) {
      ++faults_;
      stalled = true;
    }
    if (stalled) {
      std::this_thread::sleep_for(milliseconds(50));  // Holding both sides, as a partition does.
      continue;
    }
    if (!up.Flush() || !down.Flush() || up.Ended() || down.Ended()) break;
    Direction* ready = WaitReadable(up, down);
    if (ready == nullptr) continue;
    const bool is_up = ready == &up;
    // Never read past a fault's offset, so that the fault lands on that exact byte.
    int64_t limit = sizeof(buffer);
    for (int64_t at : is_up ? std::vector<int64_t>{plan.reset_after_up, plan.stall_after_up}
                            : std::vector<int64_t>{plan.cut_down_after}) {
      if (at > ready->count) limit = std::min(limit, at - ready->count);
    }
    StatusOr<size_t> n = ready->from->ReadSome(buffer, static_cast<size_t>(limit), milliseconds(0));
    if (!n.ok() && n.status().code() == StatusCode::kDeadlineExceeded) continue;
    if (!n.ok() || *n == 0) {
      ready->eof = true;  // Passed on by Flush once the bytes ahead of it are out.
      continue;
    }
    if (!is_up && reached(plan.cut_down_after, down.count)) {
      ++faults_;  // These server->robot bytes are dropped, and the robot's side closed.
      client.Close();
      break;
    }
    ready->count += static_cast<int64_t>(*n);
    if (!ready->Send(std::string_view(buffer, *n))) break;
  }
  last_up_bytes_ = up.count;
}

}  // namespace fedec::reliability
