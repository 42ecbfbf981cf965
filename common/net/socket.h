// Socket and Listener: RAII TCP sockets with deadlines, keepalive and an optional
// throttle on the sending path. The descriptor is non-blocking; every wait is a poll()
// bounded by a timeout, so a silent or slow peer can never hang the caller.
//
// Timeouts are inactivity timeouts: ReadSome fails with DEADLINE_EXCEEDED when no byte
// arrives within `timeout`, WriteAll when the peer accepts no byte for `timeout` (a 76 MB
// blob at 12 Mbit/s takes a minute, yet each write makes progress in milliseconds).
// Errors name the operation and the peer ("reading from 127.0.0.1:7070: ...").
//
// Thread-safety: a Socket may be read by one thread while another writes to it; other
// concurrent use is not safe. Listener::Accept may be called from one thread at a time.
#ifndef FEDEC_COMMON_NET_SOCKET_H_
#define FEDEC_COMMON_NET_SOCKET_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "common/net/token_bucket.h"

namespace fedec::net {

struct SocketOptions {
  bool no_delay = true;  // TCP_NODELAY: frames are written whole, so Nagle only adds latency.
  int keepalive_idle_s = 30;
  int keepalive_interval_s = 10;
  int keepalive_count = 3;
};

class Socket {
 public:
  Socket() = default;
  // Takes ownership of a connected descriptor; `peer` names it in errors.
  Socket(int fd, std::string peer);
  ~Socket();
  Socket(Socket&& other) noexcept;
  Socket& operator=(Socket&& other) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  // Resolves `address` and connects to the first address that answers within `timeout`.
  static StatusOr<Socket> Connect(const base::HostPort& address, std::chrono::milliseconds timeout,
                                  const SocketOptions& options = {});

  // Reads between 1 and `capacity` bytes into `buffer`; returns 0 at end of stream.
  StatusOr<size_t> ReadSome(char* buffer, size_t capacity, std::chrono::milliseconds timeout);
  // Writes all of `data`. With a throttle, writes it in pieces of at most
  // throttle->burst_bytes() (and kMaxWritePieceBytes), each after acquiring its tokens.
  Status WriteAll(std::string_view data, std::chrono::milliseconds timeout,
                  TokenBucket* throttle = nullptr);

  // Half-closes the sending side (the peer reads EOF).
  void ShutdownWrite();
  void Close();
  // Gives up ownership of the descriptor without closing it.
  int Release() { return std::exchange(fd_, -1); }
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& peer() const { return peer_; }

  Status ApplyOptions(const SocketOptions& options);

  static constexpr size_t kMaxWritePieceBytes = 16 * 1024;

 private:
  Status WaitFor(short events, std::chrono::milliseconds timeout, const char* what);
  int fd_ = -1;
  std::string peer_;
};

class Listener {
 public:
  Listener() = default;
  ~Listener();
  Listener(Listener&& other) noexcept;
  Listener& operator=(Listener&& other) noexcept;
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  // Binds and listens on `address` (port 0 picks a free port; see port()).
  static StatusOr<Listener> Bind(const base::HostPort& address, int backlog = 128);

  // Waits up to `timeout` for a connection. DEADLINE_EXCEEDED when none came;
  // RESOURCE_EXHAUSTED when the process is out of descriptors (back off, do not spin).
  StatusOr<Socket> Accept(std::chrono::milliseconds timeout, const SocketOptions& options = {});

  uint16_t port() const { return port_; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace fedec::net

#endif  // FEDEC_COMMON_NET_SOCKET_H_
