#include "tests/reliability/fault_proxy.h"

#include <poll.h>
#include <sys/socket.h>

#include <vector>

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

}  // namespace

StatusOr<std::unique_ptr<FaultProxy>> FaultProxy::Start(const base::HostPort& upstream) {
  std::unique_ptr<FaultProxy> p(new FaultProxy(upstream));
  ASSIGN_OR_RETURN(p->listener_, net::Listener::Bind({"127.0.0.1", 0}));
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

void FaultProxy::AcceptLoop() {
  while (!stop_.load()) {
    StatusOr<net::Socket> client = listener_.Accept(milliseconds(50));
    if (!client.ok()) continue;
    std::lock_guard<std::mutex> lock(mu_);
    FaultPlan plan;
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
  int64_t up = 0, down = 0;
  bool stalled = false;
  char buffer[16384];
  auto reached = [](int64_t at, int64_t count) { return at >= 0 && count >= at; };
  while (!stop_.load() && client.is_open() && server->is_open()) {
    if (reached(plan.reset_after_up, up)) {
      ++faults_;
      Reset(client);
      Reset(*server);
      break;
    }
    if (!stalled && reached(plan.stall_after_up, up)) {
      ++faults_;
      stalled = true;
    }
    if (stalled) {
      std::this_thread::sleep_for(milliseconds(50));  // Holding both sides, as a partition does.
      continue;
    }
    pollfd fds[2] = {{client.fd(), POLLIN, 0}, {server->fd(), POLLIN, 0}};
    if (::poll(fds, 2, 50) <= 0) continue;
    const int side = (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) ? 0 : 1;
    net::Socket& from = side == 0 ? client : *server;
    net::Socket& to = side == 0 ? *server : client;
    int64_t& count = side == 0 ? up : down;
    // Never read past a fault's offset, so that the fault lands on that exact byte.
    int64_t limit = sizeof(buffer);
    for (int64_t at : side == 0 ? std::vector<int64_t>{plan.reset_after_up, plan.stall_after_up}
                                : std::vector<int64_t>{plan.cut_down_after}) {
      if (at > count) limit = std::min(limit, at - count);
    }
    StatusOr<size_t> n = from.ReadSome(buffer, static_cast<size_t>(limit), milliseconds(0));
    if (!n.ok() && n.status().code() == StatusCode::kDeadlineExceeded) continue;
    if (!n.ok() || *n == 0) {
      to.ShutdownWrite();
      break;
    }
    if (side == 1 && reached(plan.cut_down_after, down)) {
      ++faults_;  // These server->robot bytes are dropped, and the robot's side closed.
      client.Close();
      break;
    }
    if (!to.WriteAll(std::string_view(buffer, *n), milliseconds(5000)).ok()) break;
    count += static_cast<int64_t>(*n);
  }
  last_up_bytes_ = up;
}

}  // namespace fedec::reliability
