#include "server/connection_handler.h"

#include <variant>

#include "fmt/format.h"

namespace fedec::server {
namespace {

// What the handler does after one message.
enum class Next { kContinue, kClose };

struct Dispatcher {
  proto::ServerSession& session;
  Federation& federation;
  const HandlerOptions& options;
  const std::atomic<bool>& stop;
  base::Logger log;
  Status fatal;  // Set when the federation reports trouble the daemon cannot survive.

  // Replies to a federation outcome: the value's message, or an ERROR frame.
  template <typename T, typename MakeReply>
  StatusOr<Next> Reply(const StatusOr<T>& outcome, MakeReply make_reply) {
    if (outcome.ok()) {
      RETURN_IF_ERROR(session.Send(make_reply(*outcome)));
      return Next::kContinue;
    }
    const Status& s = outcome.status();
    if (s.code() == StatusCode::kDataLoss) fatal = s;
    log.Warning("{}", s.ToString());
    RETURN_IF_ERROR(session.Send(proto::Error{ToWireError(s), std::string(s.message())}));
    return Next::kContinue;
  }

  StatusOr<Next> operator()(const proto::UploadBegin& m) {
    return Reply(federation.BeginUpload(session.robot_id(), m), [&](int64_t offset) {
      return proto::ChunkAck{m.round, static_cast<uint64_t>(offset)};
    });
  }
  StatusOr<Next> operator()(const proto::UploadChunk& m) {
    return Reply(federation.AppendChunk(session.robot_id(), m), [&](int64_t durable) {
      return proto::ChunkAck{m.round, static_cast<uint64_t>(durable)};
    });
  }
  StatusOr<Next> operator()(const proto::ModelRequest& m) {
    while (!stop.load()) {
      ModelSendPermit permit;  // Held until the model is sent.
      StatusOr<proto::ModelMsg> model = federation.WaitForModel(
          session.robot_id(), m.have_round, options.heartbeat_interval, &permit);
      if (model.status().code() == StatusCode::kDeadlineExceeded) {
        // Still waiting for the round to close: keep the robot's read deadline alive.
        RETURN_IF_ERROR(session.Send(proto::Heartbeat{}));
        continue;
      }
      return Reply(model, [](const proto::ModelMsg& msg) { return msg; });
    }
    return Next::kClose;
  }
  StatusOr<Next> operator()(const proto::Join& m) {
    ModelSendPermit permit;  // Held until the model is sent.
    return Reply(federation.Join(session.robot_id(), m, &permit),
                 [](const proto::ModelMsg& msg) { return msg; });
  }
  StatusOr<Next> operator()(const proto::StatusRequest&) {
    RETURN_IF_ERROR(session.Send(proto::StatusReply{federation.StatusJson()}));
    return Next::kContinue;
  }
  StatusOr<Next> operator()(const proto::Heartbeat&) { return Next::kContinue; }
  StatusOr<Next> operator()(const proto::Error& m) {
    log.Warning("robot reported error {}: {}", proto::ErrorCodeName(m.code), m.text);
    return Next::kClose;
  }
  template <typename Other>
  StatusOr<Next> operator()(const Other& m) {
    std::string type = proto::MessageTypeName(proto::TypeOf(proto::Message(m)));
    session.Abort(proto::ErrorCode::kProtocol, type + " is not a robot-to-server message");
    return InvalidArgumentError(fmt::format("robot sent {} after the handshake", type));
  }
};

// Adds a session's new traffic to the metrics (after each message, and at the end).
class TrafficCounter {
 public:
  TrafficCounter(const proto::Session& session, ServerMetrics* metrics)
      : session_(session), metrics_(metrics) {}
  ~TrafficCounter() { Flush(); }
  void Flush() {
    if (metrics_ == nullptr) return;
    metrics_->AddBytes(session_.bytes_received() - received_, session_.bytes_sent() - sent_);
    received_ = session_.bytes_received();
    sent_ = session_.bytes_sent();
  }

 private:
  const proto::Session& session_;
  ServerMetrics* metrics_;
  uint64_t received_ = 0;
  uint64_t sent_ = 0;
};

}  // namespace

proto::ErrorCode ToWireError(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOutOfRange: return proto::ErrorCode::kStaleRound;
    case StatusCode::kInvalidArgument: return proto::ErrorCode::kRejectedUpdate;
    case StatusCode::kNotFound: return proto::ErrorCode::kNotFound;
    case StatusCode::kUnavailable:
    case StatusCode::kResourceExhausted: return proto::ErrorCode::kBusy;
    case StatusCode::kDeadlineExceeded: return proto::ErrorCode::kTimeout;
    default: return proto::ErrorCode::kInternal;
  }
}

Status ServeConnection(proto::ServerSession& session, Federation& federation,
                       const HandlerOptions& options, const std::atomic<bool>& stop) {
  Dispatcher dispatch{session, federation, options, stop,
                      base::Logger().With("robot", session.robot_id()).With("peer", session.peer()),
                      OkStatus()};
  TrafficCounter traffic(session, options.metrics);
  while (!stop.load()) {
    traffic.Flush();
    StatusOr<proto::Message> message = session.Receive();
    traffic.Flush();  // Before the reply: a robot that has it sees its bytes counted.
    if (!message.ok()) {
      // A hang-up between messages is the normal end of a robot's visit.
      if (message.status().code() == StatusCode::kUnavailable) return OkStatus();
      return message.status();
    }
    StatusOr<Next> next = std::visit(dispatch, *message);
    if (!dispatch.fatal.ok()) return dispatch.fatal;
    if (!next.ok()) return next.status();
    if (*next == Next::kClose) break;
  }
  return OkStatus();
}

}  // namespace fedec::server
