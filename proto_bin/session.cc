#include "proto_bin/session.h"

#include <utility>

#include "fmt/format.h"

namespace fedec::proto {
namespace {

using SteadyClock = std::chrono::steady_clock;

constexpr size_t kReadBufferBytes = 64 * 1024;

// Status for an ERROR message the peer sent when another message was expected.
Status PeerError(const Error& e, const std::string& peer, const char* during) {
  return ErrorCodeToStatus(e.code, fmt::format("{} refused {}: {} {}", peer, during,
                                               ErrorCodeName(e.code), e.text));
}

}  // namespace

Session::Session(net::Socket socket, const SessionOptions& options)
    : socket_(std::move(socket)), options_(options) {
  if (options_.shared_throttle == nullptr && options_.send_rate_bits_per_s > 0) {
    own_throttle_ = std::make_unique<net::TokenBucket>(options_.send_rate_bits_per_s,
                                                       options_.send_burst_bytes, options_.clock);
  }
}

void Session::StartEncryption(const SessionKey& send, const SessionKey& receive) {
  writer_.StartEncryption(send);
  reader_.StartEncryption(receive);
}

Status Session::SendFrame(const Message& message) {
  if (!socket_.is_open()) return FailedPreconditionError("sending on a closed session");
  std::string frame = writer_.Encode(message);
  net::TokenBucket* throttle =
      options_.shared_throttle ? options_.shared_throttle : own_throttle_.get();
  Status s = socket_.WriteAll(frame, options_.io_timeout, throttle);
  if (!s.ok()) {
    socket_.Close();
    return s.WithContext(fmt::format("sending {}", MessageTypeName(TypeOf(message))));
  }
  bytes_sent_ += frame.size();
  return OkStatus();
}

Status Session::Send(const Message& message) { return SendFrame(message); }

void Session::Abort(ErrorCode code, const std::string& text) {
  if (socket_.is_open()) SendFrame(Error{code, text}).IgnoreError();
  socket_.Close();
}

StatusOr<Message> Session::Receive() { return ReceiveBy(SteadyClock::time_point::max()); }

StatusOr<Message> Session::ReceiveBy(SteadyClock::time_point deadline) {
  char buffer[kReadBufferBytes];
  while (true) {
    if (std::optional<Message> m = reader_.TakeMessage()) return std::move(*m);
    if (!socket_.is_open()) return FailedPreconditionError("receiving on a closed session");
    if (inpos_ < inbuf_.size()) {
      StatusOr<size_t> used = reader_.Feed(std::string_view(inbuf_).substr(inpos_));
      if (!used.ok()) {
        Abort(reader_.error_code(), std::string(used.status().message()));
        return used.status().WithContext(fmt::format("frame from {}", peer()));
      }
      inpos_ += *used;
      if (inpos_ == inbuf_.size()) {
        inbuf_.clear();
        inpos_ = 0;
      }
      continue;
    }
    auto timeout = options_.io_timeout;
    if (deadline != SteadyClock::time_point::max()) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
      if (left.count() <= 0) {
        Abort(ErrorCode::kTimeout, "handshake deadline passed");
        return DeadlineExceededError(fmt::format("handshake with {}: deadline passed", peer()));
      }
      timeout = std::min(timeout, left);
    }
    StatusOr<size_t> n = socket_.ReadSome(buffer, sizeof(buffer), timeout);
    if (!n.ok()) {
      socket_.Close();
      return n.status();
    }
    if (*n == 0) {
      const bool truncated = reader_.mid_frame();
      socket_.Close();
      return UnavailableError(fmt::format("{} closed the connection{}", peer(),
                                          truncated ? " in the middle of a frame" : ""));
    }
    bytes_received_ += *n;
    inbuf_.append(buffer, *n);
  }
}

StatusOr<ClientSession> ClientSession::Connect(const base::HostPort& server,
                                               const std::string& robot_id, const Psk& psk,
                                               const SessionOptions& options) {
  if (!IsValidRobotId(robot_id)) {
    return InvalidArgumentError(fmt::format("robot id '{}' is not a valid robot name", robot_id));
  }
  ASSIGN_OR_RETURN(net::Socket socket, net::Socket::Connect(server, options.connect_timeout));
  ClientSession session(std::move(socket), options);
  session.robot_id_ = robot_id;
  Status s = session.Handshake(psk);
  if (!s.ok()) {
    session.Close();
    return s.WithContext(fmt::format("authenticating to {} as {}", server.ToString(), robot_id));
  }
  return session;
}

Status ClientSession::Handshake(const Psk& psk) {
  const auto deadline = SteadyClock::now() + options_.handshake_timeout;
  HandshakeTranscript t;
  t.robot_id = robot_id_;
  t.client_nonce = RandomNonce();
  RETURN_IF_ERROR(SendFrame(Hello{kProtocolVersion, kProtocolVersion, robot_id_, t.client_nonce}));
  ASSIGN_OR_RETURN(Message reply, ReceiveBy(deadline));
  if (auto* e = std::get_if<Error>(&reply)) return PeerError(*e, peer(), "HELLO");
  auto* challenge = std::get_if<Challenge>(&reply);
  if (challenge == nullptr || challenge->version != kProtocolVersion) {
    Abort(ErrorCode::kProtocol, "expected CHALLENGE for version 1");
    return InvalidArgumentError(fmt::format("expected CHALLENGE for version {}, got {}",
                                            kProtocolVersion, MessageTypeName(TypeOf(reply))));
  }
  t.server_nonce = challenge->server_nonce;
  RETURN_IF_ERROR(SendFrame(Auth{ClientProof(psk, t)}));
  ASSIGN_OR_RETURN(reply, ReceiveBy(deadline));
  if (auto* e = std::get_if<Error>(&reply)) return PeerError(*e, peer(), "AUTH");
  auto* ok = std::get_if<AuthOk>(&reply);
  if (ok == nullptr || !ProofsEqual(ok->server_proof, ServerProof(psk, t))) {
    Abort(ErrorCode::kUnauthenticated, "server proof does not verify");
    return UnauthenticatedError("the server could not prove it holds this robot's key");
  }
  SessionKeys keys = DeriveSessionKeys(psk, t);
  StartEncryption(keys.robot_to_server, keys.server_to_robot);
  return OkStatus();
}

StatusOr<ServerSession> ServerSession::Accept(net::Socket socket, const KeyLookup& keys,
                                              const SessionOptions& options) {
  ServerSession session(std::move(socket), options);
  Status s = session.Handshake(keys);
  if (!s.ok()) {
    session.Close();
    return s.WithContext(fmt::format("handshake with {}", session.peer()));
  }
  return session;
}

Status ServerSession::Handshake(const KeyLookup& keys) {
  const auto deadline = SteadyClock::now() + options_.handshake_timeout;
  ASSIGN_OR_RETURN(Message first, ReceiveBy(deadline));
  auto* hello = std::get_if<Hello>(&first);
  if (hello == nullptr) {
    Abort(ErrorCode::kProtocol, "expected HELLO");
    return InvalidArgumentError(
        fmt::format("expected HELLO, got {}", MessageTypeName(TypeOf(first))));
  }
  if (hello->min_version > kProtocolVersion || hello->max_version < kProtocolVersion) {
    std::string text = fmt::format("robot speaks versions {}..{}; this server speaks {}",
                                   hello->min_version, hello->max_version, kProtocolVersion);
    Abort(ErrorCode::kVersionUnsupported, text);
    return FailedPreconditionError(text);
  }
  StatusOr<Psk> psk = keys(hello->robot_id);
  if (!psk.ok()) {
    Abort(ErrorCode::kUnauthenticated, "robot is not allowed to connect");
    return UnauthenticatedError(psk.status().message());
  }
  HandshakeTranscript t;
  t.robot_id = hello->robot_id;
  t.client_nonce = hello->client_nonce;
  t.server_nonce = RandomNonce();
  RETURN_IF_ERROR(SendFrame(Challenge{kProtocolVersion, t.server_nonce}));
  ASSIGN_OR_RETURN(Message second, ReceiveBy(deadline));
  auto* auth = std::get_if<Auth>(&second);
  if (auth == nullptr || !ProofsEqual(auth->client_proof, ClientProof(*psk, t))) {
    Abort(ErrorCode::kUnauthenticated, "authentication failed");
    return UnauthenticatedError(fmt::format("robot {} failed to prove it holds its key", t.robot_id));
  }
  RETURN_IF_ERROR(SendFrame(AuthOk{ServerProof(*psk, t)}));
  robot_id_ = t.robot_id;
  SessionKeys session_keys = DeriveSessionKeys(*psk, t);
  StartEncryption(session_keys.server_to_robot, session_keys.robot_to_server);
  return OkStatus();
}

}  // namespace fedec::proto
