// RobotConnection: one robot's connection as fedec-server's event loop holds it (the
// loop's side is event_loop.h): the socket, the bytes read and not yet handled, the
// frames to write, and the protocol state of PROTOCOL.md §4 run as a state machine
// instead of a blocking session:
//
//   kHello --HELLO--> kAuth --AUTH--> kReady --MODEL_REQUEST, round open--> kWaitingModel
//     any bad frame, refusal or protocol error --> kClosing (ERROR written, then closed)
//
// Handle (run on a worker thread) feeds the bytes read to the frame decoder, answers
// the handshake, hands authenticated messages to the Federation (mapping its outcomes
// to wire errors as connection_handler.h does) and appends the reply frames to the
// output. A MODEL_REQUEST while the round is open does not block a thread: the
// connection goes to kWaitingModel and SendModel (another worker task, once the round
// closed) fetches and encodes the model. An idle robot's connection holds its socket,
// the two ciphers' keys and this record; its buffers are released when empty.
//
// Thread-safety: owned by one thread at a time, handed over explicitly: the event loop,
// or the worker it gave the connection to (`busy`) until the worker hands it back.
#ifndef FEDEC_SERVER_ROBOT_CONNECTION_H_
#define FEDEC_SERVER_ROBOT_CONNECTION_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "common/base/log.h"
#include "common/base/statusor.h"
#include "common/net/socket.h"
#include "proto_bin/handshake.h"
#include "proto_bin/message_codec.h"
#include "proto_bin/session.h"
#include "server/connection_deadline.h"
#include "server/federation.h"
#include "server/metrics.h"

namespace fedec::server {

// What a worker needs to handle a connection's messages.
struct ProtocolContext {
  Federation* federation = nullptr;
  const proto::KeyLookup* keys = nullptr;
  ServerMetrics* metrics = nullptr;
};

class RobotConnection {
 public:
  enum class Phase { kHello, kAuth, kReady, kWaitingModel, kClosing };

  RobotConnection(uint64_t id, net::Socket socket, std::chrono::nanoseconds now);

  // Worker side. Handles every complete message in the input (bytes not yet a whole
  // frame stay buffered in the decoder). Replies go to the output; a refusal or a bad
  // frame writes an ERROR and moves to kClosing.
  void Handle(const ProtocolContext& context);
  // Worker side, REQUIRES: kWaitingModel and the round it waits for closed. Encodes the
  // robot's model (holding a send permit until the loop wrote it) and returns to kReady.
  // Returns false when the permit could not be had (try again later).
  bool SendModel(const ProtocolContext& context);

  // Loop side: a HEARTBEAT frame for a robot waiting for its model.
  void QueueHeartbeat();
  // Loop side: closes with ERROR{code, text} first (best effort).
  void Abort(proto::ErrorCode code, const std::string& text);

  // Output written to the socket: drops the written prefix, and the send permit and the
  // buffer's memory once all of it is out.
  void Consumed(size_t bytes);

  uint64_t id() const { return id_; }
  int fd() const { return socket_.fd(); }
  const std::string& peer() const { return socket_.peer(); }
  const std::string& robot_id() const { return robot_id_; }
  Phase phase() const { return phase_; }
  bool authenticated() const { return phase_ == Phase::kReady || phase_ == Phase::kWaitingModel; }
  uint64_t have_round() const { return have_round_; }
  // A DATA_LOSS from the federation: the daemon must stop.
  const Status& fatal() const { return fatal_; }
  // Why the connection ended (logged once when it closes), empty while it is fine.
  const std::string& end_reason() const { return end_reason_; }
  void set_end_reason(std::string reason) {
    if (end_reason_.empty()) end_reason_ = std::move(reason);
  }

  std::string& input() { return in_; }
  std::string_view pending_output() const { return std::string_view(out_).substr(out_pos_); }
  bool has_output() const { return out_pos_ < out_.size(); }
  bool mid_frame() const { return reader_.mid_frame() || !in_.empty(); }

  // Loop-owned bookkeeping.
  bool busy = false;           // A worker holds the connection.
  bool eof = false;            // The robot closed its side.
  bool counted = false;        // Counted as connected in the metrics.
  bool send_slot = false;      // Holds one of the loop's model-send slots.
  uint32_t epoll_events = 0;   // What epoll watches now.
  std::chrono::nanoseconds accepted_at{0};
  std::chrono::nanoseconds last_read_at{0};
  std::chrono::nanoseconds last_write_at{0};  // Last progress writing (or when output came).
  std::chrono::nanoseconds next_heartbeat_at{0};
  std::optional<Deadline> deadline;  // Its next deadline (none while busy).
  std::optional<std::chrono::nanoseconds> timer_at;  // Its entry in the loop's timer heap.
  bool queued_for_model = false;     // In the loop's model-send queue.
  uint64_t bytes_received = 0;
  uint64_t bytes_sent = 0;

 private:
  // One message in each phase; false when the connection must close.
  bool OnHandshakeMessage(const ProtocolContext& context, proto::Message message);
  bool OnMessage(const ProtocolContext& context, const proto::Message& message);
  bool OnModelRequest(const ProtocolContext& context, const proto::ModelRequest& m);
  // Replies with the federation's outcome, or its error as an ERROR frame.
  template <typename T, typename MakeReply>
  void Reply(const StatusOr<T>& outcome, MakeReply make_reply);
  void Queue(const proto::Message& message);
  void Refuse(proto::ErrorCode code, const std::string& text, const std::string& log_text);

  uint64_t id_;
  net::Socket socket_;
  base::Logger log_;
  Phase phase_ = Phase::kHello;
  proto::MessageReader reader_;
  proto::MessageWriter writer_;
  proto::HandshakeTranscript transcript_;
  proto::Psk psk_{};
  std::string robot_id_;
  uint64_t have_round_ = 0;
  std::string in_;
  std::string out_;
  size_t out_pos_ = 0;
  ModelSendPermit permit_;
  Status fatal_;
  std::string end_reason_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_ROBOT_CONNECTION_H_
