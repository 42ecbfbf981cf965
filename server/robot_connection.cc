#include "server/robot_connection.h"

#include <utility>
#include <variant>

#include "fmt/format.h"
#include "server/connection_handler.h"

namespace fedec::server {

RobotConnection::RobotConnection(uint64_t id, net::Socket socket, std::chrono::nanoseconds now)
    : id_(id), socket_(std::move(socket)), log_(base::Logger().With("peer", socket_.peer())) {
  accepted_at = last_read_at = last_write_at = now;
}

void RobotConnection::Queue(const proto::Message& message) {
  out_ += writer_.Encode(message);
}

void RobotConnection::Refuse(proto::ErrorCode code, const std::string& text,
                             const std::string& log_text) {
  log_.Warning("refused: {}", log_text);
  Abort(code, text);
}

void RobotConnection::Abort(proto::ErrorCode code, const std::string& text) {
  if (phase_ == Phase::kClosing) return;
  Queue(proto::Error{code, text});
  phase_ = Phase::kClosing;
  set_end_reason(fmt::format("closed after ERROR {}: {}", proto::ErrorCodeName(code), text));
}

void RobotConnection::QueueHeartbeat() { Queue(proto::Heartbeat{}); }

void RobotConnection::Consumed(size_t bytes) {
  out_pos_ += bytes;
  if (out_pos_ < out_.size()) return;
  std::string().swap(out_);  // An idle robot holds no buffer.
  out_pos_ = 0;
  permit_ = ModelSendPermit();
}

void RobotConnection::Handle(const ProtocolContext& context) {
  size_t used_bytes = 0;
  while (phase_ != Phase::kClosing && phase_ != Phase::kWaitingModel) {
    if (std::optional<proto::Message> m = reader_.TakeMessage()) {
      const bool keep = authenticated() ? OnMessage(context, *m)
                                        : OnHandshakeMessage(context, std::move(*m));
      if (!keep) break;
      continue;
    }
    if (used_bytes == in_.size()) break;
    StatusOr<size_t> used = reader_.Feed(std::string_view(in_).substr(used_bytes));
    if (!used.ok()) {
      const std::string text(used.status().message());
      if (authenticated()) {
        set_end_reason(fmt::format("frame from {}: {}", peer(), text));
        Abort(reader_.error_code(), text);
      } else {
        Refuse(reader_.error_code(), text, fmt::format("handshake with {}: frame from {}: {}",
                                                       peer(), peer(), text));
      }
      break;
    }
    used_bytes += *used;
  }
  in_.erase(0, used_bytes);
  if (in_.empty()) std::string().swap(in_);
}

bool RobotConnection::OnHandshakeMessage(const ProtocolContext& context, proto::Message message) {
  const std::string during = fmt::format("handshake with {}", peer());
  if (phase_ == Phase::kHello) {
    auto* hello = std::get_if<proto::Hello>(&message);
    if (hello == nullptr) {
      Refuse(proto::ErrorCode::kProtocol, "expected HELLO",
             fmt::format("{}: expected HELLO, got {}", during,
                         proto::MessageTypeName(proto::TypeOf(message))));
      return false;
    }
    if (hello->min_version > proto::kProtocolVersion || hello->max_version < proto::kProtocolVersion) {
      std::string text = fmt::format("robot speaks versions {}..{}; this server speaks {}",
                                     hello->min_version, hello->max_version, proto::kProtocolVersion);
      Refuse(proto::ErrorCode::kVersionUnsupported, text, during + ": " + text);
      return false;
    }
    StatusOr<proto::Psk> psk = (*context.keys)(hello->robot_id);
    if (!psk.ok()) {
      Refuse(proto::ErrorCode::kUnauthenticated, "robot is not allowed to connect",
             fmt::format("{}: {}", during, psk.status().message()));
      return false;
    }
    psk_ = *psk;
    transcript_.robot_id = hello->robot_id;
    transcript_.client_nonce = hello->client_nonce;
    transcript_.server_nonce = proto::RandomNonce();
    Queue(proto::Challenge{proto::kProtocolVersion, transcript_.server_nonce});
    phase_ = Phase::kAuth;
    return true;
  }
  auto* auth = std::get_if<proto::Auth>(&message);
  if (auth == nullptr || !proto::ProofsEqual(auth->client_proof, proto::ClientProof(psk_, transcript_))) {
    Refuse(proto::ErrorCode::kUnauthenticated, "authentication failed",
           fmt::format("{}: robot {} failed to prove it holds its key", during,
                       transcript_.robot_id));
    return false;
  }
  Queue(proto::AuthOk{proto::ServerProof(psk_, transcript_)});
  robot_id_ = transcript_.robot_id;
  const proto::SessionKeys keys = proto::DeriveSessionKeys(psk_, transcript_);
  writer_.StartEncryption(keys.server_to_robot);
  reader_.StartEncryption(keys.robot_to_server);
  psk_ = {};
  log_ = log_.With("robot", robot_id_);
  phase_ = Phase::kReady;
  return true;
}

template <typename T, typename MakeReply>
void RobotConnection::Reply(const StatusOr<T>& outcome, MakeReply make_reply) {
  if (outcome.ok()) {
    Queue(make_reply(*outcome));
    return;
  }
  const Status& s = outcome.status();
  if (s.code() == StatusCode::kDataLoss) fatal_ = s;
  log_.Warning("{}", s.ToString());
  Queue(proto::Error{ToWireError(s), std::string(s.message())});
}

bool RobotConnection::OnMessage(const ProtocolContext& context, const proto::Message& message) {
  Federation& f = *context.federation;
  if (auto* m = std::get_if<proto::UploadBegin>(&message)) {
    Reply(f.BeginUpload(robot_id_, *m), [&](int64_t offset) {
      return proto::ChunkAck{m->round, static_cast<uint64_t>(offset)};
    });
  } else if (auto* m = std::get_if<proto::UploadChunk>(&message)) {
    Reply(f.AppendChunk(robot_id_, *m), [&](int64_t durable) {
      return proto::ChunkAck{m->round, static_cast<uint64_t>(durable)};
    });
  } else if (auto* m = std::get_if<proto::ModelRequest>(&message)) {
    return OnModelRequest(context, *m);
  } else if (auto* m = std::get_if<proto::Join>(&message)) {
    ModelSendPermit permit;  // Held until the loop wrote the model.
    Reply(f.Join(robot_id_, *m, &permit), [](const proto::ModelMsg& msg) { return msg; });
    permit_ = std::move(permit);
  } else if (std::holds_alternative<proto::StatusRequest>(message)) {
    Queue(proto::StatusReply{f.StatusJson()});
  } else if (std::holds_alternative<proto::Heartbeat>(message)) {
    // Keeps the read deadline alive; nothing to answer.
  } else if (auto* e = std::get_if<proto::Error>(&message)) {
    log_.Warning("robot reported error {}: {}", proto::ErrorCodeName(e->code), e->text);
    set_end_reason("the robot reported an error");
    phase_ = Phase::kClosing;
  } else {
    const std::string type = proto::MessageTypeName(proto::TypeOf(message));
    set_end_reason(fmt::format("robot sent {} after the handshake", type));
    Abort(proto::ErrorCode::kProtocol, type + " is not a robot-to-server message");
  }
  return fatal_.ok() && phase_ != Phase::kClosing;
}

bool RobotConnection::OnModelRequest(const ProtocolContext& context, const proto::ModelRequest& m) {
  have_round_ = m.have_round;
  phase_ = Phase::kWaitingModel;
  // The answer when it is there already (or nothing to wait for); else the connection
  // waits without a thread until the round closes (SendModel).
  SendModel(context);
  return fatal_.ok() && phase_ == Phase::kReady;
}

bool RobotConnection::SendModel(const ProtocolContext& context) {
  ModelSendPermit permit;
  StatusOr<proto::ModelMsg> model = context.federation->WaitForModel(
      robot_id_, have_round_, std::chrono::milliseconds(0), &permit);
  if (model.status().code() == StatusCode::kDeadlineExceeded) return false;  // Not yet.
  phase_ = Phase::kReady;
  if (model.status().code() == StatusCode::kUnavailable) {  // Shutting down.
    set_end_reason(std::string(model.status().message()));
    phase_ = Phase::kClosing;
    return true;
  }
  Reply(model, [](const proto::ModelMsg& msg) { return msg; });
  permit_ = std::move(permit);
  return true;
}

}  // namespace fedec::server
