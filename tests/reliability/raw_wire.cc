#include "tests/reliability/raw_wire.h"

#include <thread>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/frame.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

void AppendU32(uint32_t v, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

}  // namespace

std::string FrameHeaderBytes(uint8_t version, uint8_t type, uint16_t flags, uint32_t payload_len,
                             uint32_t raw_len) {
  std::string h(proto::kFrameMagic, 4);
  h.push_back(static_cast<char>(version));
  h.push_back(static_cast<char>(type));
  h.push_back(static_cast<char>(flags & 0xff));
  h.push_back(static_cast<char>(flags >> 8));
  AppendU32(payload_len, &h);
  AppendU32(raw_len, &h);
  return h;
}

std::string PlainFrame(uint8_t version, uint8_t type, uint16_t flags, std::string_view payload,
                       uint32_t raw_len) {
  std::string frame =
      FrameHeaderBytes(version, type, flags, static_cast<uint32_t>(payload.size()), raw_len);
  frame.append(payload);
  return frame;
}

RawConnection::RawConnection(net::Socket socket)
    : socket_(std::move(socket)), reader_(std::make_unique<proto::MessageReader>()) {}

StatusOr<RawConnection> RawConnection::Connect(const base::HostPort& server) {
  ASSIGN_OR_RETURN(net::Socket socket, net::Socket::Connect(server, milliseconds(3000)));
  return RawConnection(std::move(socket));
}

Status RawConnection::Write(std::string_view bytes) {
  return socket_.WriteAll(bytes, milliseconds(5000));
}

Status RawConnection::WriteSlowly(std::string_view bytes, size_t piece,
                                  std::chrono::milliseconds gap) {
  for (size_t at = 0; at < bytes.size(); at += piece) {
    RETURN_IF_ERROR(Write(bytes.substr(at, piece)));
    if (at + piece < bytes.size()) std::this_thread::sleep_for(gap);
  }
  return OkStatus();
}

CloseObservation RawConnection::AwaitClose(std::chrono::milliseconds timeout) {
  CloseObservation seen;
  const auto start = SteadyClock::now();
  const auto deadline = start + timeout;
  char buffer[16384];
  while (SteadyClock::now() < deadline) {
    auto left = std::chrono::duration_cast<milliseconds>(deadline - SteadyClock::now());
    StatusOr<size_t> n = socket_.ReadSome(buffer, sizeof(buffer), std::max(left, milliseconds(1)));
    if (!n.ok() && n.status().code() == StatusCode::kDeadlineExceeded) break;
    if (!n.ok() || *n == 0) {
      seen.closed = true;
      seen.close_ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
      break;
    }
    seen.bytes_received += *n;
    pending_.append(buffer, *n);
    while (!pending_.empty() && !reader_->failed()) {
      StatusOr<size_t> used = reader_->Feed(pending_);
      if (!used.ok()) break;
      pending_.erase(0, *used);
      if (std::optional<proto::Message> m = reader_->TakeMessage()) {
        if (auto* e = std::get_if<proto::Error>(&*m)) {
          if (!seen.error) seen.error = *e;
        } else {
          ++seen.other_messages;
        }
      }
    }
  }
  socket_.Close();
  return seen;
}

Status RawConnection::Handshake(const std::string& robot_id, const proto::Psk& psk,
                                size_t piece_bytes, std::chrono::milliseconds gap) {
  auto send = [&](const std::string& frame) {
    return piece_bytes > 0 ? WriteSlowly(frame, piece_bytes, gap) : Write(frame);
  };
  proto::HandshakeTranscript t;
  t.robot_id = robot_id;
  t.client_nonce = proto::RandomNonce();
  RETURN_IF_ERROR(send(Frame(proto::Hello{1, 1, robot_id, t.client_nonce})));
  ASSIGN_OR_RETURN(proto::Message reply, Receive(milliseconds(3000)));
  auto* challenge = std::get_if<proto::Challenge>(&reply);
  if (challenge == nullptr) return UnauthenticatedError("handshake: no CHALLENGE");
  t.server_nonce = challenge->server_nonce;
  RETURN_IF_ERROR(send(Frame(proto::Auth{proto::ClientProof(psk, t)})));
  ASSIGN_OR_RETURN(reply, Receive(milliseconds(3000)));
  auto* ok = std::get_if<proto::AuthOk>(&reply);
  if (ok == nullptr || !proto::ProofsEqual(ok->server_proof, proto::ServerProof(psk, t))) {
    return UnauthenticatedError("handshake: no valid AUTH_OK");
  }
  proto::SessionKeys keys = proto::DeriveSessionKeys(psk, t);
  send_cipher_ = std::make_unique<proto::FrameCipher>(keys.robot_to_server);
  reader_->StartEncryption(keys.server_to_robot);
  return OkStatus();
}

std::string RawConnection::SealFrame(proto::MessageType type, uint16_t flags,
                                     std::string_view stored, uint32_t raw_len) {
  CHECK(send_cipher_ != nullptr) << "SealFrame before Handshake";
  const std::string header =
      FrameHeaderBytes(proto::kProtocolVersion, static_cast<uint8_t>(type), flags | proto::kFlagEncrypted,
             static_cast<uint32_t>(stored.size() + proto::kAeadTagBytes), raw_len);
  std::string frame = header;
  send_cipher_->Seal(header, stored, &frame);
  return frame;
}

std::string RawConnection::Frame(const proto::Message& message) {
  std::string body = proto::EncodeBody(message);
  const auto type = proto::TypeOf(message);
  if (send_cipher_ != nullptr) {
    return SealFrame(type, 0, body, static_cast<uint32_t>(body.size()));
  }
  return PlainFrame(proto::kProtocolVersion, static_cast<uint8_t>(type), 0, body,
                    static_cast<uint32_t>(body.size()));
}

StatusOr<proto::Message> RawConnection::Receive(std::chrono::milliseconds timeout) {
  const auto deadline = SteadyClock::now() + timeout;
  char buffer[16384];
  while (true) {
    if (std::optional<proto::Message> m = reader_->TakeMessage()) return std::move(*m);
    if (!pending_.empty()) {
      ASSIGN_OR_RETURN(size_t used, reader_->Feed(pending_));
      pending_.erase(0, used);
      continue;
    }
    auto left = std::chrono::duration_cast<milliseconds>(deadline - SteadyClock::now());
    if (left.count() <= 0) return DeadlineExceededError("raw receive: no message in time");
    ASSIGN_OR_RETURN(size_t n, socket_.ReadSome(buffer, sizeof(buffer), left));
    if (n == 0) return UnavailableError("raw receive: the server closed the connection");
    pending_.append(buffer, n);
  }
}

}  // namespace fedec::reliability
