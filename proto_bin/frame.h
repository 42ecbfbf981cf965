// Frame: the unit of the fedec wire protocol. Every message travels as one frame, a
// 16-byte header followed by `payload_len` bytes of payload (PROTOCOL.md §2):
//
//   offset size field
//   0      4    magic        "FDEC" (0x46 0x44 0x45 0x43)
//   4      1    version      protocol major version, kProtocolVersion (1)
//   5      1    type         MessageType
//   6      2    flags        u16 LE; bit 0 COMPRESSED (zlib), bit 1 ENCRYPTED; others 0
//   8      4    payload_len  u32 LE; bytes that follow the header
//   12     4    raw_len      u32 LE; body length once decrypted and inflated
//
// Before authentication frames are plaintext, uncompressed and at most
// kPreAuthMaxFrameBytes long; after it every frame is ENCRYPTED (its payload is the AEAD
// ciphertext of the stored body followed by a 16-byte tag, with the header as associated
// data). Each type has a cap on raw_len (FrameCaps); payload_len may exceed it by the tag
// only, since an encoder never sends a compressed body larger than the raw one.
//
// Thread-safety: constants and pure functions.
#ifndef FEDEC_PROTO_BIN_FRAME_H_
#define FEDEC_PROTO_BIN_FRAME_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/statusor.h"

namespace fedec::proto {

inline constexpr char kFrameMagic[4] = {'F', 'D', 'E', 'C'};
inline constexpr uint8_t kProtocolVersion = 1;
inline constexpr size_t kFrameHeaderBytes = 16;
inline constexpr size_t kAeadTagBytes = 16;
// No frame before authentication, header included, exceeds this.
inline constexpr uint32_t kPreAuthMaxFrameBytes = 1024;

inline constexpr uint16_t kFlagCompressed = 1u << 0;
inline constexpr uint16_t kFlagEncrypted = 1u << 1;
inline constexpr uint16_t kKnownFlags = kFlagCompressed | kFlagEncrypted;

enum class MessageType : uint8_t {
  kHello = 0x01,
  kChallenge = 0x02,
  kAuth = 0x03,
  kAuthOk = 0x04,
  kError = 0x05,
  kUploadBegin = 0x10,
  kUploadChunk = 0x11,
  kChunkAck = 0x12,
  kModelRequest = 0x20,
  kModel = 0x21,
  kJoin = 0x30,
  kStatusRequest = 0x40,
  kStatusReply = 0x41,
  kHeartbeat = 0x50,
};

// The code carried by an ERROR message (PROTOCOL.md §6). Stable on the wire.
enum class ErrorCode : uint16_t {
  kProtocol = 1,            // Malformed or unexpected frame; the stream is desynchronised.
  kVersionUnsupported = 2,  // The peer speaks another major version.
  kTooLarge = 3,            // A declared length exceeds the cap of its type.
  kBadPayload = 4,          // The body does not decode (inflate, lengths, trailing bytes).
  kUnauthenticated = 5,     // Unknown robot, revoked or wrong key, bad proof or tag.
  kStaleRound = 6,          // An upload for a round that is not the open one.
  kRejectedUpdate = 7,      // The update failed validation (shape, finiteness, norm).
  kBusy = 8,                // The server cannot take this now; retry with backoff.
  kInternal = 9,            // The server failed (disk); retry with backoff.
  kNotFound = 10,           // Nothing to send (no model yet).
  kTimeout = 11,            // A deadline passed.
};

struct FrameHeader {
  uint8_t version = kProtocolVersion;
  MessageType type = MessageType::kHeartbeat;
  uint16_t flags = 0;
  uint32_t payload_len = 0;
  uint32_t raw_len = 0;
  friend bool operator==(const FrameHeader&, const FrameHeader&) = default;
};

// "HELLO", "UPLOAD_CHUNK", ...; "TYPE_0x7f" for an unknown value.
std::string MessageTypeName(MessageType type);
std::string MessageTypeNameOf(uint8_t type);
bool IsKnownMessageType(uint8_t type);
// HELLO, CHALLENGE, AUTH, AUTH_OK: the types of the handshake, only valid before it ends.
bool IsHandshakeType(MessageType type);
std::string ErrorCodeName(ErrorCode code);

// The largest raw_len (decoded body bytes) a frame of `type` may declare.
uint32_t RawLenCap(MessageType type);

// Appends the 16 header bytes.
void AppendFrameHeader(const FrameHeader& header, std::string* out);
// Parses 16 bytes into their fields without judging them (see FrameDecoder).
// REQUIRES: bytes.size() == kFrameHeaderBytes.
FrameHeader ParseFrameHeaderFields(std::string_view bytes);

// The verdict on a header: OK, or the wire error to answer with and why.
struct HeaderVerdict {
  ErrorCode code = ErrorCode::kProtocol;
  std::string reason;  // Empty when the header is acceptable.
  bool ok() const { return reason.empty(); }
};
// Judges a parsed header in the current phase, in the order of PROTOCOL.md §7: magic,
// version, type, reserved flags, phase rules, caps, length consistency.
HeaderVerdict CheckFrameHeader(std::string_view header_bytes, bool authenticated);

// The Status a wire error becomes locally (kTooLarge -> RESOURCE_EXHAUSTED, ...).
Status ErrorCodeToStatus(ErrorCode code, std::string_view message);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_FRAME_H_
