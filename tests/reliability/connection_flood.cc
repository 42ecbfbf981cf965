#include "tests/reliability/connection_flood.h"

#include <thread>

#include "tests/reliability/raw_wire.h"

namespace fedec::reliability {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Trickler {
  net::Socket socket;
  bool slow = false;
  bool open = true;
  size_t sent = 0;
  Clock::time_point connected;
};

// True when the server has closed the socket (EOF or error); drains what it sent.
bool ServerClosed(net::Socket& socket) {
  char buffer[2048];
  while (true) {
    StatusOr<size_t> n = socket.ReadSome(buffer, sizeof(buffer), milliseconds(0));
    if (!n.ok()) return n.status().code() != StatusCode::kDeadlineExceeded;
    if (*n == 0) return true;
  }
}

}  // namespace

FloodResult RunConnectionFlood(const base::HostPort& server, int slow, int silent,
                               std::chrono::milliseconds byte_interval,
                               std::chrono::milliseconds deadline) {
  const std::string hello =
      PlainFrame(1, 0x01, 0, std::string("\x01\x01\x02\x00r1", 6) + std::string(32, '\1'), 38);
  FloodResult result;
  std::vector<Trickler> conns;
  // One pass over the open connections: notice closes, trickle a byte when due.
  auto next_byte = Clock::now();
  auto pass = [&] {
    const bool send_byte = Clock::now() >= next_byte;
    if (send_byte) next_byte += byte_interval;
    int open = 0;
    for (Trickler& t : conns) {
      if (!t.open) continue;
      bool closed = ServerClosed(t.socket);
      if (!closed && t.slow && send_byte && t.sent < hello.size()) {
        closed = !t.socket.WriteAll(hello.substr(t.sent++, 1), milliseconds(100)).ok();
      }
      if (closed) {
        t.open = false;
        ++result.closed;
        result.close_s.push_back(std::chrono::duration<double>(Clock::now() - t.connected).count());
        t.socket.Close();
      }
      open += t.open;
    }
    return open;
  };
  for (int i = 0; i < slow + silent; ++i) {
    StatusOr<net::Socket> s = net::Socket::Connect(server, milliseconds(2000));
    if (!s.ok()) {
      ++result.refused;
      continue;
    }
    conns.push_back({std::move(*s), i < slow, true, 0, Clock::now()});
    ++result.opened;
    if (i % 50 == 49) pass();
  }
  // The deadline runs from the last connect: with a full accept backlog, connecting a
  // thousand sockets takes seconds by itself.
  const auto start = Clock::now();
  while (Clock::now() - start < deadline && pass() > 0) {
    std::this_thread::sleep_for(milliseconds(10));  // The pace of the poll, not a sync.
  }
  return result;
}

}  // namespace fedec::reliability
