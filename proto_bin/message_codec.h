// MessageWriter and MessageReader: messages to frame bytes and back, the whole receive
// pipeline of PROTOCOL.md §7 as a socket-free state machine:
//
//   bytes -> FrameDecoder (header judged, caps checked before buffering)
//         -> FrameCipher::Open (authenticated before anything else is done)
//         -> InflateExact (bounded at the declared raw_len)
//         -> DecodeBody (every field checked, no trailing bytes) -> Message
//
// Before StartEncryption both sides exchange plaintext, uncompressed handshake frames;
// after it every frame is compressed when that helps and always sealed.
// A reader that failed stays failed; error_code() says which ERROR to answer with.
//
// Thread-safety: not thread-safe; one writer per sending thread, one reader per receiver.
#ifndef FEDEC_PROTO_BIN_MESSAGE_CODEC_H_
#define FEDEC_PROTO_BIN_MESSAGE_CODEC_H_

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "common/base/statusor.h"
#include "proto_bin/frame_cipher.h"
#include "proto_bin/frame_decoder.h"
#include "proto_bin/message.h"

namespace fedec::proto {

class MessageWriter {
 public:
  // After this call every frame is sealed with `send_key`.
  void StartEncryption(const SessionKey& send_key);
  bool encrypted() const { return cipher_ != nullptr; }

  // The frame bytes of `message`. REQUIRES: before encryption, only handshake and ERROR
  // messages; after it, no handshake message (CHECKed: sending them is a bug).
  std::string Encode(const Message& message);

 private:
  std::unique_ptr<FrameCipher> cipher_;
};

class MessageReader {
 public:
  // After this call every frame must be sealed with `receive_key`.
  void StartEncryption(const SessionKey& receive_key);
  bool encrypted() const { return cipher_ != nullptr; }

  // Consumes bytes from the front of `bytes`, at most up to the end of one frame, and
  // returns how many it consumed. When that frame completes, its message waits in
  // TakeMessage. Any bad frame fails the reader (see error_code()).
  StatusOr<size_t> Feed(std::string_view bytes);
  std::optional<Message> TakeMessage();

  bool failed() const { return !status_.ok(); }
  const Status& status() const { return status_; }
  // The wire error for the failure. REQUIRES: failed().
  ErrorCode error_code() const { return error_code_; }
  bool mid_frame() const { return decoder_.mid_frame(); }
  size_t buffered_bytes() const { return decoder_.buffered_bytes(); }

 private:
  Status Fail(ErrorCode code, const Status& status);
  Status Process(Frame frame);

  FrameDecoder decoder_;
  std::unique_ptr<FrameCipher> cipher_;
  std::optional<Message> message_;
  Status status_;
  ErrorCode error_code_ = ErrorCode::kProtocol;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_MESSAGE_CODEC_H_
