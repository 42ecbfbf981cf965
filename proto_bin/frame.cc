#include "proto_bin/frame.h"

#include <cstring>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"

namespace fedec::proto {
namespace {

constexpr uint32_t KiB = 1024;
constexpr uint32_t MiB = 1024 * 1024;

}  // namespace

std::string MessageTypeName(MessageType type) { return MessageTypeNameOf(uint8_t(type)); }

std::string MessageTypeNameOf(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello: return "HELLO";
    case MessageType::kChallenge: return "CHALLENGE";
    case MessageType::kAuth: return "AUTH";
    case MessageType::kAuthOk: return "AUTH_OK";
    case MessageType::kError: return "ERROR";
    case MessageType::kUploadBegin: return "UPLOAD_BEGIN";
    case MessageType::kUploadChunk: return "UPLOAD_CHUNK";
    case MessageType::kChunkAck: return "CHUNK_ACK";
    case MessageType::kModelRequest: return "MODEL_REQUEST";
    case MessageType::kModel: return "MODEL";
    case MessageType::kJoin: return "JOIN";
    case MessageType::kStatusRequest: return "STATUS_REQUEST";
    case MessageType::kStatusReply: return "STATUS_REPLY";
    case MessageType::kHeartbeat: return "HEARTBEAT";
  }
  return fmt::format("TYPE_0x{:02x}", type);
}

bool IsKnownMessageType(uint8_t type) {
  return MessageTypeNameOf(type).rfind("TYPE_", 0) != 0;
}

bool IsHandshakeType(MessageType type) {
  return type == MessageType::kHello || type == MessageType::kChallenge ||
         type == MessageType::kAuth || type == MessageType::kAuthOk;
}

std::string ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kProtocol: return "ERR_PROTOCOL";
    case ErrorCode::kVersionUnsupported: return "VERSION_UNSUPPORTED";
    case ErrorCode::kTooLarge: return "ERR_TOO_LARGE";
    case ErrorCode::kBadPayload: return "ERR_BAD_PAYLOAD";
    case ErrorCode::kUnauthenticated: return "ERR_UNAUTHENTICATED";
    case ErrorCode::kStaleRound: return "STALE_ROUND";
    case ErrorCode::kRejectedUpdate: return "REJECTED_UPDATE";
    case ErrorCode::kBusy: return "BUSY";
    case ErrorCode::kInternal: return "ERR_INTERNAL";
    case ErrorCode::kNotFound: return "NOT_FOUND";
    case ErrorCode::kTimeout: return "TIMEOUT";
  }
  return fmt::format("ERROR_{}", static_cast<int>(code));
}

uint32_t RawLenCap(MessageType type) {
  switch (type) {
    case MessageType::kHello: return 128;
    case MessageType::kChallenge: return 64;
    case MessageType::kAuth: return 64;
    case MessageType::kAuthOk: return 64;
    case MessageType::kError: return 1 * KiB;
    case MessageType::kUploadBegin: return 4 * KiB;
    case MessageType::kUploadChunk: return 4 * MiB + 64;
    case MessageType::kChunkAck: return 32;
    case MessageType::kModelRequest: return 32;
    case MessageType::kModel: return 128 * MiB + 64;
    case MessageType::kJoin: return 4 * KiB;
    case MessageType::kStatusRequest: return 32;
    case MessageType::kStatusReply: return 1 * MiB;
    case MessageType::kHeartbeat: return 32;
  }
  return 0;
}

void AppendFrameHeader(const FrameHeader& header, std::string* out) {
  out->append(kFrameMagic, 4);
  ByteWriter w(out);
  w.U8(header.version);
  w.U8(static_cast<uint8_t>(header.type));
  w.U16(header.flags);
  w.U32(header.payload_len);
  w.U32(header.raw_len);
}

FrameHeader ParseFrameHeaderFields(std::string_view bytes) {
  CHECK_EQ(bytes.size(), kFrameHeaderBytes);
  ByteReader r(bytes.substr(4));
  FrameHeader h;
  h.version = r.U8();
  h.type = static_cast<MessageType>(r.U8());
  h.flags = r.U16();
  h.payload_len = r.U32();
  h.raw_len = r.U32();
  return h;
}

namespace {

HeaderVerdict Fail(ErrorCode code, std::string reason) { return HeaderVerdict{code, reason}; }

// Version, type and reserved flags, after the magic.
HeaderVerdict CheckKind(const FrameHeader& h, const std::string& name) {
  if (h.version != kProtocolVersion) {
    return Fail(ErrorCode::kVersionUnsupported,
                fmt::format("protocol version {} is not supported (this side speaks {})",
                            h.version, kProtocolVersion));
  }
  if (!IsKnownMessageType(static_cast<uint8_t>(h.type))) {
    return Fail(ErrorCode::kProtocol, fmt::format("unknown message type {}", name));
  }
  if ((h.flags & ~kKnownFlags) != 0) {
    return Fail(ErrorCode::kProtocol,
                fmt::format("reserved flag bits 0x{:04x} set on {}", h.flags & ~kKnownFlags,
                            name));
  }
  return {};
}

// The phase rules: before authentication only the handshake (and ERROR), unflagged and
// under the pre-authentication cap; after it, no handshake and everything encrypted.
HeaderVerdict CheckPhase(const FrameHeader& h, const std::string& name, bool authenticated) {
  if (!authenticated) {
    if (h.type != MessageType::kError && !IsHandshakeType(h.type)) {
      return Fail(ErrorCode::kUnauthenticated, fmt::format("{} before authentication", name));
    }
    if (h.flags != 0) {
      return Fail(ErrorCode::kProtocol,
                  fmt::format("flags 0x{:04x} on {} before authentication", h.flags, name));
    }
    if (uint64_t(h.payload_len) + kFrameHeaderBytes > kPreAuthMaxFrameBytes) {
      return Fail(ErrorCode::kTooLarge,
                  fmt::format("{} payload {} bytes exceeds the pre-authentication cap of {}",
                              name, h.payload_len, kPreAuthMaxFrameBytes - kFrameHeaderBytes));
    }
    return {};
  }
  if (IsHandshakeType(h.type)) {
    return Fail(ErrorCode::kProtocol, fmt::format("{} after authentication", name));
  }
  if ((h.flags & kFlagEncrypted) == 0) {
    return Fail(ErrorCode::kProtocol, fmt::format("unencrypted {} after authentication", name));
  }
  return {};
}

// The per-type caps, then the consistency of payload_len, raw_len and the flags.
HeaderVerdict CheckLengths(const FrameHeader& h, const std::string& name) {
  const uint32_t cap = RawLenCap(h.type);
  if (h.raw_len > cap) {
    return Fail(ErrorCode::kTooLarge,
                fmt::format("{} raw_len {} bytes exceeds cap {}", name, h.raw_len, cap));
  }
  const uint64_t overhead = (h.flags & kFlagEncrypted) != 0 ? kAeadTagBytes : 0;
  if (uint64_t(h.payload_len) > uint64_t(cap) + overhead) {
    return Fail(ErrorCode::kTooLarge, fmt::format("{} payload {} bytes exceeds cap {}", name,
                                                  h.payload_len, uint64_t(cap) + overhead));
  }
  if (uint64_t(h.payload_len) < overhead) {
    return Fail(ErrorCode::kProtocol,
                fmt::format("{} payload {} bytes is shorter than its tag", name, h.payload_len));
  }
  const uint64_t stored = h.payload_len - overhead;
  if ((h.flags & kFlagCompressed) == 0 && stored != h.raw_len) {
    return Fail(ErrorCode::kProtocol,
                fmt::format("uncompressed {} stores {} bytes but declares raw_len {}", name,
                            stored, h.raw_len));
  }
  if ((h.flags & kFlagCompressed) != 0 && (stored == 0 || stored > h.raw_len)) {
    return Fail(ErrorCode::kProtocol,
                fmt::format("compressed {} stores {} bytes for raw_len {}", name, stored,
                            h.raw_len));
  }
  return {};
}

}  // namespace

HeaderVerdict CheckFrameHeader(std::string_view bytes, bool authenticated) {
  if (std::memcmp(bytes.data(), kFrameMagic, 4) != 0) {
    return Fail(ErrorCode::kProtocol,
                fmt::format("bad magic 0x{:02x}{:02x}{:02x}{:02x} (want \"FDEC\")",
                            uint8_t(bytes[0]), uint8_t(bytes[1]), uint8_t(bytes[2]),
                            uint8_t(bytes[3])));
  }
  const FrameHeader h = ParseFrameHeaderFields(bytes);
  const std::string name = MessageTypeNameOf(static_cast<uint8_t>(h.type));
  if (HeaderVerdict v = CheckKind(h, name); !v.ok()) return v;
  if (HeaderVerdict v = CheckPhase(h, name, authenticated); !v.ok()) return v;
  return CheckLengths(h, name);
}

Status ErrorCodeToStatus(ErrorCode code, std::string_view message) {
  switch (code) {
    case ErrorCode::kTooLarge: return ResourceExhaustedError(message);
    case ErrorCode::kUnauthenticated: return UnauthenticatedError(message);
    case ErrorCode::kStaleRound: return FailedPreconditionError(message);
    case ErrorCode::kRejectedUpdate: return InvalidArgumentError(message);
    case ErrorCode::kBusy: return UnavailableError(message);
    case ErrorCode::kInternal: return UnavailableError(message);
    case ErrorCode::kNotFound: return NotFoundError(message);
    case ErrorCode::kTimeout: return DeadlineExceededError(message);
    case ErrorCode::kVersionUnsupported: return FailedPreconditionError(message);
    case ErrorCode::kProtocol:
    case ErrorCode::kBadPayload: return InvalidArgumentError(message);
  }
  return UnknownError(message);
}

}  // namespace fedec::proto
