// Session: a blocking, deadline-aware, authenticated and encrypted message channel over one
// TCP connection, the mechanism the robot and server daemons talk through without ever
// touching bytes. ClientSession::Connect (robot side) and ServerSession::Accept (server
// side) run the handshake of PROTOCOL.md §4; afterwards Send and Receive move typed
// Messages, every frame sealed with the session's keys, and the robot's sending path
// paced by a token bucket (12 Mbit/s by default).
//
// Failure handling follows PROTOCOL.md §7: when Receive meets a bad frame it answers with
// an ERROR of the matching code (best effort), closes the connection and returns the
// error; the session is then dead and the caller reconnects (with net::Backoff). An ERROR
// message from the peer is returned as a Message, so policy code decides what it means.
//
// Thread-safety: one thread may Send while another Receives; nothing else is safe.
#ifndef FEDEC_PROTO_BIN_SESSION_H_
#define FEDEC_PROTO_BIN_SESSION_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/base/clock.h"
#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "common/net/socket.h"
#include "common/net/token_bucket.h"
#include "proto_bin/handshake.h"
#include "proto_bin/message.h"
#include "proto_bin/message_codec.h"

namespace fedec::proto {

struct SessionOptions {
  std::chrono::milliseconds connect_timeout{5000};
  // The whole handshake must finish within this (the pre-authentication deadline that
  // closes slowloris connections, RELIABILITY.md A8).
  std::chrono::milliseconds handshake_timeout{2000};
  // Receive and Send fail when the peer is silent (or accepts nothing) this long.
  std::chrono::milliseconds io_timeout{30000};
  // Pace of this side's sending path; 0 = unthrottled. Robots default to 12 Mbit/s.
  double send_rate_bits_per_s = 0;
  int64_t send_burst_bytes = net::kDefaultBurstBytes;
  // When set, pace with this bucket instead (a server downlink shared by connections).
  net::TokenBucket* shared_throttle = nullptr;
  base::Clock* clock = base::Clock::Real();  // The throttle's clock.
};

class Session {
 public:
  Session(Session&&) noexcept = default;
  Session& operator=(Session&&) noexcept = default;
  virtual ~Session() = default;

  // Sends one message. REQUIRES: not a handshake message.
  Status Send(const Message& message);
  // The next message, waiting at most io_timeout for each piece of it.
  StatusOr<Message> Receive();
  // Sends ERROR{code, text} (best effort) and closes.
  void Abort(ErrorCode code, const std::string& text);
  void Close() { socket_.Close(); }

  const std::string& robot_id() const { return robot_id_; }
  const std::string& peer() const { return socket_.peer(); }
  uint64_t bytes_sent() const { return bytes_sent_; }
  uint64_t bytes_received() const { return bytes_received_; }
  // For callers that multiplex many sessions with poll/epoll: the descriptor to watch
  // for input, and whether bytes already read sit unparsed in the session (a poll on the
  // descriptor would not report them; Receive would not block on them).
  int fd() const { return socket_.fd(); }
  bool has_buffered_input() const { return inpos_ < inbuf_.size(); }

 protected:
  Session(net::Socket socket, const SessionOptions& options);
  // Receives the next message before `deadline` (steady clock) and fails on bad frames.
  StatusOr<Message> ReceiveBy(std::chrono::steady_clock::time_point deadline);
  Status SendFrame(const Message& message);
  void StartEncryption(const SessionKey& send, const SessionKey& receive);

  net::Socket socket_;
  SessionOptions options_;
  std::unique_ptr<net::TokenBucket> own_throttle_;
  MessageWriter writer_;
  MessageReader reader_;
  std::string inbuf_;
  size_t inpos_ = 0;
  std::string robot_id_;
  uint64_t bytes_sent_ = 0;
  uint64_t bytes_received_ = 0;
};

class ClientSession : public Session {
 public:
  // Connects to `server` and authenticates as `robot_id` with `psk`. Fails with
  // UNAUTHENTICATED when the server refuses the robot or cannot prove it holds the key,
  // FAILED_PRECONDITION on a version mismatch, UNAVAILABLE / DEADLINE_EXCEEDED on network
  // trouble (retry with backoff).
  static StatusOr<ClientSession> Connect(const base::HostPort& server, const std::string& robot_id,
                                         const Psk& psk, const SessionOptions& options = {});

 private:
  using Session::Session;
  Status Handshake(const Psk& psk);
};

// Returns the key of a robot allowed to connect; any error refuses it.
using KeyLookup = std::function<StatusOr<Psk>(const std::string& robot_id)>;

class ServerSession : public Session {
 public:
  // Runs the server side of the handshake on an accepted connection. Every failure has
  // already been answered with an ERROR and the connection closed.
  static StatusOr<ServerSession> Accept(net::Socket socket, const KeyLookup& keys,
                                        const SessionOptions& options = {});

 private:
  using Session::Session;
  Status Handshake(const KeyLookup& keys);
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_SESSION_H_
