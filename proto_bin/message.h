// Message: the typed messages of the fedec protocol and their body encodings
// (PROTOCOL.md §5). A body is the decoded content of one frame; EncodeBody and DecodeBody
// translate between the structs here and those bytes. DecodeBody checks every length
// against its limit before copying and rejects trailing bytes, so a body either decodes to
// exactly one valid message or to an ERR_BAD_PAYLOAD status.
//
// Thread-safety: value types and pure functions.
#ifndef FEDEC_PROTO_BIN_MESSAGE_H_
#define FEDEC_PROTO_BIN_MESSAGE_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/base/statusor.h"
#include "proto_bin/frame.h"
#include "proto_bin/sha256.h"

namespace fedec::proto {

using Nonce = std::array<uint8_t, 32>;
using Proof = std::array<uint8_t, 32>;

inline constexpr size_t kMaxRobotIdBytes = 64;
inline constexpr size_t kMaxEmbeddingFloats = 512;
inline constexpr size_t kMaxErrorTextBytes = 512;
inline constexpr size_t kMaxChunkBytes = 4 * 1024 * 1024;
inline constexpr size_t kMaxModelBlobBytes = 128 * 1024 * 1024;
inline constexpr size_t kMaxStatusJsonBytes = 1024 * 1024 - 8;
inline constexpr int32_t kNoiseCluster = -1;

// Robot → server, first frame: who the robot claims to be and its fresh nonce.
struct Hello {
  uint8_t min_version = kProtocolVersion;
  uint8_t max_version = kProtocolVersion;
  std::string robot_id;  // 1..64 bytes of [A-Za-z0-9._-].
  Nonce client_nonce{};
  friend bool operator==(const Hello&, const Hello&) = default;
};
// Server → robot: the chosen version and the server's fresh nonce.
struct Challenge {
  uint8_t version = kProtocolVersion;
  Nonce server_nonce{};
  friend bool operator==(const Challenge&, const Challenge&) = default;
};
// Robot → server: MAC proving the robot holds the key (PROTOCOL.md §4).
struct Auth {
  Proof client_proof{};
  friend bool operator==(const Auth&, const Auth&) = default;
};
// Server → robot: MAC proving the server holds the same key. Last plaintext frame.
struct AuthOk {
  Proof server_proof{};
  friend bool operator==(const AuthOk&, const AuthOk&) = default;
};
struct Error {
  ErrorCode code = ErrorCode::kProtocol;
  std::string text;  // At most 512 bytes (EncodeBody truncates longer texts).
  friend bool operator==(const Error&, const Error&) = default;
};
// Robot → server: opens (or resumes) the upload of one round's update.
struct UploadBegin {
  uint64_t round = 0;
  std::string robot_id;
  uint64_t num_samples = 0;
  std::vector<float> embedding;  // At most 512 floats.
  Sha256 blob_sha256{};          // Of the whole weight blob being uploaded.
  uint64_t total_bytes = 0;      // Of the whole weight blob.
  uint32_t chunk_size_bytes = 0;  // 1..kMaxChunkBytes.
  friend bool operator==(const UploadBegin&, const UploadBegin&) = default;
};
// Robot → server: bytes [offset, offset + bytes.size()) of the round's blob.
struct UploadChunk {
  uint64_t round = 0;
  uint64_t offset = 0;
  std::string bytes;  // At most kMaxChunkBytes.
  friend bool operator==(const UploadChunk&, const UploadChunk&) = default;
};
// Server → robot: bytes [0, durable_bytes) of the round's blob are on disk. Sent in reply
// to UPLOAD_BEGIN (where to resume) and to each chunk; durable_bytes == total_bytes means
// the upload is committed.
struct ChunkAck {
  uint64_t round = 0;
  uint64_t durable_bytes = 0;
  friend bool operator==(const ChunkAck&, const ChunkAck&) = default;
};
// Robot → server: send the model of my cluster newer than `have_round`.
struct ModelRequest {
  uint64_t have_round = 0;
  friend bool operator==(const ModelRequest&, const ModelRequest&) = default;
};
// Server → robot: the cluster model of `round`, or kNoiseCluster with an empty blob.
struct ModelMsg {
  uint64_t round = 0;
  int32_t cluster_id = kNoiseCluster;
  std::string blob;  // A weight blob (blob_format.h), at most kMaxModelBlobBytes.
  friend bool operator==(const ModelMsg&, const ModelMsg&) = default;
};
// New robot → server: place me in a cluster by my embedding.
struct Join {
  uint64_t num_samples = 0;
  std::vector<float> embedding;
  friend bool operator==(const Join&, const Join&) = default;
};
struct StatusRequest {
  friend bool operator==(const StatusRequest&, const StatusRequest&) = default;
};
struct StatusReply {
  std::string json;  // DESIGN.md §3 `status` fields.
  friend bool operator==(const StatusReply&, const StatusReply&) = default;
};
struct Heartbeat {
  uint64_t sender_unix_ms = 0;
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

using Message = std::variant<Hello, Challenge, Auth, AuthOk, Error, UploadBegin, UploadChunk,
                             ChunkAck, ModelRequest, ModelMsg, Join, StatusRequest,
                             StatusReply, Heartbeat>;

MessageType TypeOf(const Message& message);

// True for 1..64 bytes of [A-Za-z0-9._-].
bool IsValidRobotId(std::string_view id);

// The body bytes of `message`. REQUIRES: the message respects the limits above (CHECKed;
// a too long error text is truncated instead).
std::string EncodeBody(const Message& message);

// Decodes the body of a frame of `type`. Errors are INVALID_ARGUMENT naming the type and
// the offending field.
StatusOr<Message> DecodeBody(MessageType type, std::string_view body);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_MESSAGE_H_
