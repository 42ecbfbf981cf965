#include "common/net/socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <memory>
#include <utility>

#include "fmt/format.h"

namespace fedec::net {
namespace {

std::string AddressText(const sockaddr* sa) {
  char host[INET6_ADDRSTRLEN] = "?";
  uint16_t port = 0;
  if (sa->sa_family == AF_INET) {
    auto* in = reinterpret_cast<const sockaddr_in*>(sa);
    inet_ntop(AF_INET, &in->sin_addr, host, sizeof(host));
    port = ntohs(in->sin_port);
    return fmt::format("{}:{}", host, port);
  }
  if (sa->sa_family == AF_INET6) {
    auto* in6 = reinterpret_cast<const sockaddr_in6*>(sa);
    inet_ntop(AF_INET6, &in6->sin6_addr, host, sizeof(host));
    port = ntohs(in6->sin6_port);
  }
  return fmt::format("[{}]:{}", host, port);
}

Status SetNonBlocking(int fd) {
  int flags = fcntl(fd, F_GETFL, 0);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    return ErrnoToStatus(errno, "setting O_NONBLOCK");
  }
  return OkStatus();
}

struct AddrInfoDeleter {
  void operator()(addrinfo* ai) const { freeaddrinfo(ai); }
};

StatusOr<std::unique_ptr<addrinfo, AddrInfoDeleter>> Resolve(const base::HostPort& address,
                                                             bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  addrinfo* result = nullptr;
  const std::string port = std::to_string(address.port);
  int rc = getaddrinfo(address.host.c_str(), port.c_str(), &hints, &result);
  if (rc != 0) {
    return UnavailableError(
        fmt::format("resolving {}: {}", address.ToString(), gai_strerror(rc)));
  }
  return std::unique_ptr<addrinfo, AddrInfoDeleter>(result);
}

// Connects one resolved address within `timeout`; returns the descriptor.
StatusOr<int> ConnectOne(const addrinfo* ai, std::chrono::milliseconds timeout) {
  int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
  if (fd < 0) return ErrnoToStatus(errno, "creating a socket");
  Socket guard(fd, AddressText(ai->ai_addr));
  RETURN_IF_ERROR(SetNonBlocking(fd));
  if (connect(fd, ai->ai_addr, ai->ai_addrlen) != 0 && errno != EINPROGRESS) {
    return ErrnoToStatus(errno, fmt::format("connecting to {}", guard.peer()));
  }
  pollfd p{fd, POLLOUT, 0};
  int rc;
  do {
    rc = poll(&p, 1, static_cast<int>(timeout.count()));
  } while (rc < 0 && errno == EINTR);
  if (rc == 0) {
    return DeadlineExceededError(
        fmt::format("connecting to {}: no answer within {} ms", guard.peer(), timeout.count()));
  }
  int err = 0;
  socklen_t len = sizeof(err);
  getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
  if (rc < 0 || err != 0) {
    return ErrnoToStatus(rc < 0 ? errno : err, fmt::format("connecting to {}", guard.peer()));
  }
  return guard.Release();
}

}  // namespace

Socket::Socket(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}

Socket::~Socket() { Close(); }

Socket::Socket(Socket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), peer_(std::move(other.peer_)) {}

Socket& Socket::operator=(Socket&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = std::exchange(other.fd_, -1);
    peer_ = std::move(other.peer_);
  }
  return *this;
}

void Socket::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void Socket::ShutdownWrite() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_WR);
}

Status Socket::ApplyOptions(const SocketOptions& options) {
  int one = 1;
  if (options.no_delay && setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one)) != 0) {
    return ErrnoToStatus(errno, "setting TCP_NODELAY");
  }
  if (options.keepalive_idle_s > 0) {
    if (setsockopt(fd_, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof(one)) != 0 ||
        setsockopt(fd_, IPPROTO_TCP, TCP_KEEPIDLE, &options.keepalive_idle_s, sizeof(int)) != 0 ||
        setsockopt(fd_, IPPROTO_TCP, TCP_KEEPINTVL, &options.keepalive_interval_s,
                   sizeof(int)) != 0 ||
        setsockopt(fd_, IPPROTO_TCP, TCP_KEEPCNT, &options.keepalive_count, sizeof(int)) != 0) {
      return ErrnoToStatus(errno, "setting TCP keepalive");
    }
  }
  return OkStatus();
}

StatusOr<Socket> Socket::Connect(const base::HostPort& address,
                                 std::chrono::milliseconds timeout,
                                 const SocketOptions& options) {
  ASSIGN_OR_RETURN(auto addresses, Resolve(address, /*passive=*/false));
  Status last = UnavailableError(fmt::format("connecting to {}: no address", address.ToString()));
  for (const addrinfo* ai = addresses.get(); ai != nullptr; ai = ai->ai_next) {
    StatusOr<int> fd = ConnectOne(ai, timeout);
    if (!fd.ok()) {
      last = fd.status();
      continue;
    }
    Socket socket(*fd, AddressText(ai->ai_addr));
    RETURN_IF_ERROR(socket.ApplyOptions(options));
    return socket;
  }
  return last;
}

Status Socket::WaitFor(short events, std::chrono::milliseconds timeout, const char* what) {
  pollfd p{fd_, events, 0};
  int rc;
  do {
    rc = poll(&p, 1, static_cast<int>(std::max<int64_t>(0, timeout.count())));
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) return ErrnoToStatus(errno, fmt::format("{} {}", what, peer_));
  if (rc == 0) {
    return DeadlineExceededError(
        fmt::format("{} {}: nothing for {} ms", what, peer_, timeout.count()));
  }
  return OkStatus();
}

StatusOr<size_t> Socket::ReadSome(char* buffer, size_t capacity,
                                  std::chrono::milliseconds timeout) {
  if (fd_ < 0) return FailedPreconditionError("reading from a closed socket");
  while (true) {
    ssize_t n = ::recv(fd_, buffer, capacity, 0);
    if (n >= 0) return static_cast<size_t>(n);
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      return ErrnoToStatus(errno, fmt::format("reading from {}", peer_));
    }
    RETURN_IF_ERROR(WaitFor(POLLIN, timeout, "reading from"));
  }
}

Status Socket::WriteAll(std::string_view data, std::chrono::milliseconds timeout,
                        TokenBucket* throttle) {
  if (fd_ < 0) return FailedPreconditionError("writing to a closed socket");
  size_t piece_cap = kMaxWritePieceBytes;
  if (throttle) piece_cap = std::min<size_t>(piece_cap, throttle->burst_bytes());
  while (!data.empty()) {
    std::string_view piece = data.substr(0, piece_cap);
    if (throttle) throttle->Acquire(static_cast<int64_t>(piece.size()));
    while (!piece.empty()) {
      ssize_t n = ::send(fd_, piece.data(), piece.size(), MSG_NOSIGNAL);
      if (n >= 0) {
        piece.remove_prefix(static_cast<size_t>(n));
        data.remove_prefix(static_cast<size_t>(n));
        continue;
      }
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        return ErrnoToStatus(errno, fmt::format("writing to {}", peer_));
      }
      RETURN_IF_ERROR(WaitFor(POLLOUT, timeout, "writing to"));
    }
  }
  return OkStatus();
}

Listener::~Listener() {
  if (fd_ >= 0) ::close(fd_);
}

Listener::Listener(Listener&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), port_(other.port_) {}

Listener& Listener::operator=(Listener&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    port_ = other.port_;
  }
  return *this;
}

StatusOr<Listener> Listener::Bind(const base::HostPort& address, int backlog) {
  ASSIGN_OR_RETURN(auto addresses, Resolve(address, /*passive=*/true));
  const addrinfo* ai = addresses.get();
  Listener l;
  l.fd_ = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
  if (l.fd_ < 0) return ErrnoToStatus(errno, "creating a listening socket");
  int one = 1;
  setsockopt(l.fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (bind(l.fd_, ai->ai_addr, ai->ai_addrlen) != 0) {
    return ErrnoToStatus(errno, fmt::format("binding {}", address.ToString()));
  }
  if (listen(l.fd_, backlog) != 0) {
    return ErrnoToStatus(errno, fmt::format("listening on {}", address.ToString()));
  }
  RETURN_IF_ERROR(SetNonBlocking(l.fd_));
  sockaddr_storage bound{};
  socklen_t len = sizeof(bound);
  getsockname(l.fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  l.port_ = bound.ss_family == AF_INET6
                ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  return l;
}

StatusOr<Socket> Listener::Accept(std::chrono::milliseconds timeout,
                                  const SocketOptions& options) {
  while (true) {
    sockaddr_storage peer{};
    socklen_t len = sizeof(peer);
    int fd = accept4(fd_, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd >= 0) {
      Socket socket(fd, AddressText(reinterpret_cast<sockaddr*>(&peer)));
      RETURN_IF_ERROR(socket.ApplyOptions(options));
      return socket;
    }
    if (errno == EINTR || errno == ECONNABORTED) continue;
    if (errno == EMFILE || errno == ENFILE) {
      return ResourceExhaustedError(
          fmt::format("accepting on port {}: out of file descriptors", port_));
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      return ErrnoToStatus(errno, fmt::format("accepting on port {}", port_));
    }
    pollfd p{fd_, POLLIN, 0};
    int rc;
    do {
      rc = poll(&p, 1, static_cast<int>(timeout.count()));
    } while (rc < 0 && errno == EINTR);
    if (rc < 0) return ErrnoToStatus(errno, fmt::format("waiting on port {}", port_));
    if (rc == 0) {
      return DeadlineExceededError(
          fmt::format("accepting on port {}: no connection within {} ms", port_, timeout.count()));
    }
  }
}

}  // namespace fedec::net
