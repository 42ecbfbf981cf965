// RawConnection: a TCP connection to the live server that writes whatever bytes a test
// chooses — foreign protocols, lying headers, zip bombs, frames sealed with a valid key
// but a malformed body — and observes how the server answers: the first ERROR frame, and
// how long after the offending bytes the server closed the connection.
//
// Handshake() runs the robot's side of PROTOCOL.md §4 by hand (the same libsodium
// functions the real client uses), so that after it SealFrame can build post-auth frames
// with any header fields: the test owns the frame counter and the header bytes, which
// ClientSession never lets a caller touch.
//
// Thread-safety: one thread per connection.
#ifndef FEDEC_TESTS_RELIABILITY_RAW_WIRE_H_
#define FEDEC_TESTS_RELIABILITY_RAW_WIRE_H_

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "common/base/net_address.h"
#include "common/net/socket.h"
#include "proto_bin/frame_cipher.h"
#include "proto_bin/handshake.h"
#include "proto_bin/message.h"
#include "proto_bin/message_codec.h"

namespace fedec::reliability {

// How the server ended (or did not end) a connection after a probe.
struct CloseObservation {
  bool closed = false;          // EOF or reset seen before the timeout.
  double close_ms = 0;          // From the AwaitClose call to the EOF.
  std::optional<proto::Error> error;  // The first ERROR frame the server sent, if any.
  int other_messages = 0;       // Non-ERROR messages: the server accepted something.
  size_t bytes_received = 0;
};

class RawConnection {
 public:
  static StatusOr<RawConnection> Connect(const base::HostPort& server);
  // Over an already connected socket (a socketpair in the session fuzz target).
  static RawConnection Over(net::Socket socket) { return RawConnection(std::move(socket)); }

  Status Write(std::string_view bytes);
  // Writes `bytes` in pieces of `piece` bytes with `gap` between them.
  Status WriteSlowly(std::string_view bytes, size_t piece, std::chrono::milliseconds gap);
  // Reads until the server closes or `timeout` passes, decoding its frames.
  CloseObservation AwaitClose(std::chrono::milliseconds timeout);

  // Authenticates as `robot_id`; afterwards frames must be sealed. With piece_bytes > 0
  // the handshake frames are written that many bytes at a time, `gap` apart (A4).
  Status Handshake(const std::string& robot_id, const proto::Psk& psk, size_t piece_bytes = 0,
                   std::chrono::milliseconds gap = std::chrono::milliseconds(0));
  // A post-auth frame: header {type, flags | ENCRYPTED, payload_len, raw_len} and the
  // sealed `stored` body. `raw_len` may lie; that is the point.
  std::string SealFrame(proto::MessageType type, uint16_t flags, std::string_view stored,
                        uint32_t raw_len);
  // A well-formed frame for `message`: plaintext before Handshake, sealed after.
  std::string Frame(const proto::Message& message);
  // The next message from the server within `timeout`.
  StatusOr<proto::Message> Receive(std::chrono::milliseconds timeout);

  net::Socket& socket() { return socket_; }

 private:
  explicit RawConnection(net::Socket socket);

  net::Socket socket_;
  std::unique_ptr<proto::FrameCipher> send_cipher_;
  std::unique_ptr<proto::MessageReader> reader_;
  std::string pending_;  // Received bytes not yet fed to the reader.
};

// The 16 header bytes with arbitrary fields.
std::string FrameHeaderBytes(uint8_t version, uint8_t type, uint16_t flags, uint32_t payload_len,
                             uint32_t raw_len);
// A plaintext frame with arbitrary header fields (pre-auth probes).
std::string PlainFrame(uint8_t version, uint8_t type, uint16_t flags, std::string_view payload,
                       uint32_t raw_len);

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_RAW_WIRE_H_
