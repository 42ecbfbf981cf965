// FrameDecoder: the incremental state machine that cuts a byte stream into frames
// (ZeroMQ's v2_decoder is the model). It owns no socket: bytes are pushed in with Feed, in
// pieces of any size down to one byte, so the same code serves the session, the tests and
// the fuzzers.
//
//   kHeader  -- 16 bytes --> judge the header (CheckFrameHeader) --> kPayload
//   kPayload -- payload_len bytes --> a complete Frame, back to kHeader
//   any bad header --> kFailed (sticky; the stream is desynchronised, close it)
//
// The header is judged, caps included, before a single payload byte is buffered, and
// the payload buffer grows only as bytes arrive, so a peer can make it hold no more than
// the cap of the type it declared (1 KiB before authentication). Feed stops at the end of
// each frame so that the owner can change phase (set_authenticated) between frames.
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_PROTO_BIN_FRAME_DECODER_H_
#define FEDEC_PROTO_BIN_FRAME_DECODER_H_

#include <optional>
#include <string>
#include <string_view>

#include "proto_bin/frame.h"

namespace fedec::proto {

struct Frame {
  FrameHeader header;
  std::string header_bytes;  // The 16 bytes as received (the AEAD associated data).
  std::string payload;
};

class FrameDecoder {
 public:
  enum class State { kHeader, kPayload, kFailed };

  // Consumes bytes from the front of `bytes`, stopping after the first complete frame or
  // at the first error, and returns how many it consumed. After a complete frame
  // has_frame() is true and Feed consumes nothing until TakeFrame.
  size_t Feed(std::string_view bytes);

  bool has_frame() const { return frame_.has_value(); }
  // REQUIRES: has_frame().
  Frame TakeFrame();

  bool failed() const { return state_ == State::kFailed; }
  // The wire error and reason of the failure. REQUIRES: failed().
  const HeaderVerdict& error() const { return error_; }
  State state() const { return state_; }
  // True between the first byte of a frame and its last: an EOF now truncates a frame.
  bool mid_frame() const;
  // Bytes held for the frame in progress (header or payload).
  size_t buffered_bytes() const { return header_.size() + payload_.size(); }

  void set_authenticated(bool authenticated) { authenticated_ = authenticated; }
  bool authenticated() const { return authenticated_; }

 private:
  State state_ = State::kHeader;
  bool authenticated_ = false;
  std::string header_;
  FrameHeader parsed_;
  std::string payload_;
  std::optional<Frame> frame_;
  HeaderVerdict error_;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_FRAME_DECODER_H_
