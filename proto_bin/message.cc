#include "proto_bin/message.h"

#include <cmath>
#include <cstring>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"

namespace fedec::proto {
namespace {

template <size_t N>
void PutArray(ByteWriter& w, const std::array<uint8_t, N>& a) {
  w.Bytes(std::string_view(reinterpret_cast<const char*>(a.data()), N));
}

template <size_t N>
std::array<uint8_t, N> GetArray(ByteReader& r) {
  std::array<uint8_t, N> a{};
  std::string_view bytes = r.Bytes(N);
  if (bytes.size() == N) std::memcpy(a.data(), bytes.data(), N);
  return a;
}

// The body of each message type, field by field (PROTOCOL.md §6).
void Put(const Hello& m, ByteWriter& w) {
  CHECK(IsValidRobotId(m.robot_id)) << m.robot_id;
  w.U8(m.min_version);
  w.U8(m.max_version);
  w.String16(m.robot_id);
  PutArray(w, m.client_nonce);
}
void Put(const Challenge& m, ByteWriter& w) {
  w.U8(m.version);
  PutArray(w, m.server_nonce);
}
void Put(const Auth& m, ByteWriter& w) { PutArray(w, m.client_proof); }
void Put(const AuthOk& m, ByteWriter& w) { PutArray(w, m.server_proof); }
void Put(const Error& m, ByteWriter& w) {
  w.U16(static_cast<uint16_t>(m.code));
  w.String16(std::string_view(m.text).substr(0, kMaxErrorTextBytes));
}
void Put(const UploadBegin& m, ByteWriter& w) {
  CHECK(IsValidRobotId(m.robot_id)) << m.robot_id;
  CHECK_LE(m.embedding.size(), kMaxEmbeddingFloats);
  w.U64(m.round);
  w.String16(m.robot_id);
  w.U64(m.num_samples);
  w.FloatArray16(m.embedding);
  PutArray(w, m.blob_sha256);
  w.U64(m.total_bytes);
  w.U32(m.chunk_size_bytes);
}
void Put(const UploadChunk& m, ByteWriter& w) {
  CHECK_LE(m.bytes.size(), kMaxChunkBytes);
  w.U64(m.round);
  w.U64(m.offset);
  w.Bytes32(m.bytes);
}
void Put(const ChunkAck& m, ByteWriter& w) {
  w.U64(m.round);
  w.U64(m.durable_bytes);
}
void Put(const ModelRequest& m, ByteWriter& w) { w.U64(m.have_round); }
void Put(const ModelMsg& m, ByteWriter& w) {
  CHECK_LE(m.blob.size(), kMaxModelBlobBytes);
  w.U64(m.round);
  w.I32(m.cluster_id);
  w.Bytes32(m.blob);
}
void Put(const Join& m, ByteWriter& w) {
  CHECK_LE(m.embedding.size(), kMaxEmbeddingFloats);
  w.U64(m.num_samples);
  w.FloatArray16(m.embedding);
}
void Put(const StatusRequest&, ByteWriter&) {}
void Put(const StatusReply& m, ByteWriter& w) {
  CHECK_LE(m.json.size(), kMaxStatusJsonBytes);
  w.Bytes32(m.json);
}
void Put(const Heartbeat& m, ByteWriter& w) { w.U64(m.sender_unix_ms); }

void EncodeTo(const Message& message, ByteWriter& w) {
  std::visit([&w](const auto& m) { Put(m, w); }, message);
}

// Readers of the bodies that have more than one field. Each leaves `r` failed on a short
// or over-long field and sets *why when a field is read but invalid.
Hello GetHello(ByteReader& r, std::string* why) {
  Hello m;
  m.min_version = r.U8();
  m.max_version = r.U8();
  m.robot_id = r.String16(kMaxRobotIdBytes);
  m.client_nonce = GetArray<32>(r);
  if (r.ok() && !IsValidRobotId(m.robot_id)) *why = "robot_id is not a valid robot name";
  return m;
}
Challenge GetChallenge(ByteReader& r) {
  Challenge m;
  m.version = r.U8();
  m.server_nonce = GetArray<32>(r);
  return m;
}
Error GetError(ByteReader& r) {
  Error m;
  m.code = static_cast<ErrorCode>(r.U16());
  m.text = r.String16(kMaxErrorTextBytes);
  return m;
}
UploadBegin GetUploadBegin(ByteReader& r, std::string* why) {
  UploadBegin m;
  m.round = r.U64();
  m.robot_id = r.String16(kMaxRobotIdBytes);
  m.num_samples = r.U64();
  m.embedding = r.FloatArray16(kMaxEmbeddingFloats);
  m.blob_sha256 = GetArray<32>(r);
  m.total_bytes = r.U64();
  m.chunk_size_bytes = r.U32();
  if (r.ok() && !IsValidRobotId(m.robot_id)) *why = "robot_id is not a valid robot name";
  if (r.ok() && (m.chunk_size_bytes == 0 || m.chunk_size_bytes > kMaxChunkBytes)) {
    *why = fmt::format("chunk_size_bytes {} outside [1, {}]", m.chunk_size_bytes, kMaxChunkBytes);
  }
  return m;
}
UploadChunk GetUploadChunk(ByteReader& r) {
  UploadChunk m;
  m.round = r.U64();
  m.offset = r.U64();
  m.bytes = std::string(r.Bytes32(kMaxChunkBytes));
  return m;
}
ChunkAck GetChunkAck(ByteReader& r) {
  ChunkAck m;
  m.round = r.U64();
  m.durable_bytes = r.U64();
  return m;
}
ModelMsg GetModel(ByteReader& r) {
  ModelMsg m;
  m.round = r.U64();
  m.cluster_id = r.I32();
  m.blob = std::string(r.Bytes32(kMaxModelBlobBytes));
  return m;
}
Join GetJoin(ByteReader& r) {
  Join m;
  m.num_samples = r.U64();
  m.embedding = r.FloatArray16(kMaxEmbeddingFloats);
  return m;
}

// Reads the body of `type`; leaves `r` failed on a short or over-long field.
Message DecodeFrom(MessageType type, ByteReader& r, std::string* why) {
  switch (type) {
    case MessageType::kHello: return GetHello(r, why);
    case MessageType::kChallenge: return GetChallenge(r);
    case MessageType::kAuth: return Auth{GetArray<32>(r)};
    case MessageType::kAuthOk: return AuthOk{GetArray<32>(r)};
    case MessageType::kError: return GetError(r);
    case MessageType::kUploadBegin: return GetUploadBegin(r, why);
    case MessageType::kUploadChunk: return GetUploadChunk(r);
    case MessageType::kChunkAck: return GetChunkAck(r);
    case MessageType::kModelRequest: return ModelRequest{r.U64()};
    case MessageType::kModel: return GetModel(r);
    case MessageType::kJoin: return GetJoin(r);
    case MessageType::kStatusRequest: return StatusRequest{};
    case MessageType::kStatusReply: return StatusReply{std::string(r.Bytes32(kMaxStatusJsonBytes))};
    case MessageType::kHeartbeat: return Heartbeat{r.U64()};
  }
  r.Fail();
  *why = "unknown type";
  return Heartbeat{};
}

}  // namespace

MessageType TypeOf(const Message& message) {
  static constexpr MessageType kByIndex[] = {
      MessageType::kHello,        MessageType::kChallenge,     MessageType::kAuth,
      MessageType::kAuthOk,       MessageType::kError,         MessageType::kUploadBegin,
      MessageType::kUploadChunk,  MessageType::kChunkAck,      MessageType::kModelRequest,
      MessageType::kModel,        MessageType::kJoin,          MessageType::kStatusRequest,
      MessageType::kStatusReply,  MessageType::kHeartbeat};
  static_assert(std::size(kByIndex) == std::variant_size_v<Message>);
  return kByIndex[message.index()];
}

bool IsValidRobotId(std::string_view id) {
  if (id.empty() || id.size() > kMaxRobotIdBytes) return false;
  for (char c : id) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string EncodeBody(const Message& message) {
  std::string out;
  ByteWriter w(&out);
  EncodeTo(message, w);
  return out;
}

StatusOr<Message> DecodeBody(MessageType type, std::string_view body) {
  ByteReader r(body);
  std::string why;
  Message m = DecodeFrom(type, r, &why);
  if (!r.ok()) {
    return InvalidArgumentError(fmt::format("{} body of {} bytes: a field is short or over its "
                                            "limit at byte {}",
                                            MessageTypeName(type), body.size(), r.position()));
  }
  if (!why.empty()) {
    return InvalidArgumentError(fmt::format("{} body: {}", MessageTypeName(type), why));
  }
  if (!r.AtCleanEnd()) {
    return InvalidArgumentError(fmt::format("{} body: {} trailing bytes after the message",
                                            MessageTypeName(type), r.remaining()));
  }
  return m;
}

}  // namespace fedec::proto
