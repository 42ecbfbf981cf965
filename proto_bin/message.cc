#include "proto_bin/message.h"

#include <cmath>
#include <cstring>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"

namespace fedec::proto {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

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

void EncodeTo(const Message& message, ByteWriter& w) {
  std::visit(
      Overloaded{
          [&](const Hello& m) {
            CHECK(IsValidRobotId(m.robot_id)) << m.robot_id;
            w.U8(m.min_version);
            w.U8(m.max_version);
            w.String16(m.robot_id);
            PutArray(w, m.client_nonce);
          },
          [&](const Challenge& m) {
            w.U8(m.version);
            PutArray(w, m.server_nonce);
          },
          [&](const Auth& m) { PutArray(w, m.client_proof); },
          [&](const AuthOk& m) { PutArray(w, m.server_proof); },
          [&](const Error& m) {
            w.U16(static_cast<uint16_t>(m.code));
            w.String16(std::string_view(m.text).substr(0, kMaxErrorTextBytes));
          },
          [&](const UploadBegin& m) {
            CHECK(IsValidRobotId(m.robot_id)) << m.robot_id;
            CHECK_LE(m.embedding.size(), kMaxEmbeddingFloats);
            w.U64(m.round);
            w.String16(m.robot_id);
            w.U64(m.num_samples);
            w.FloatArray16(m.embedding);
            PutArray(w, m.blob_sha256);
            w.U64(m.total_bytes);
            w.U32(m.chunk_size_bytes);
          },
          [&](const UploadChunk& m) {
            CHECK_LE(m.bytes.size(), kMaxChunkBytes);
            w.U64(m.round);
            w.U64(m.offset);
            w.Bytes32(m.bytes);
          },
          [&](const ChunkAck& m) {
            w.U64(m.round);
            w.U64(m.durable_bytes);
          },
          [&](const ModelRequest& m) { w.U64(m.have_round); },
          [&](const ModelMsg& m) {
            CHECK_LE(m.blob.size(), kMaxModelBlobBytes);
            w.U64(m.round);
            w.I32(m.cluster_id);
            w.Bytes32(m.blob);
          },
          [&](const Join& m) {
            CHECK_LE(m.embedding.size(), kMaxEmbeddingFloats);
            w.U64(m.num_samples);
            w.FloatArray16(m.embedding);
          },
          [&](const StatusRequest&) {},
          [&](const StatusReply& m) {
            CHECK_LE(m.json.size(), kMaxStatusJsonBytes);
            w.Bytes32(m.json);
          },
          [&](const Heartbeat& m) { w.U64(m.sender_unix_ms); },
      },
      message);
}

// Reads the body of `type`; leaves `r` failed on a short or over-long field.
Message DecodeFrom(MessageType type, ByteReader& r, std::string* why) {
  switch (type) {
    case MessageType::kHello: {
      Hello m;
      m.min_version = r.U8();
      m.max_version = r.U8();
      m.robot_id = r.String16(kMaxRobotIdBytes);
      m.client_nonce = GetArray<32>(r);
      if (r.ok() && !IsValidRobotId(m.robot_id)) *why = "robot_id is not a valid robot name";
      return m;
    }
    case MessageType::kChallenge: {
      Challenge m;
      m.version = r.U8();
      m.server_nonce = GetArray<32>(r);
      return m;
    }
    case MessageType::kAuth: return Auth{GetArray<32>(r)};
    case MessageType::kAuthOk: return AuthOk{GetArray<32>(r)};
    case MessageType::kError: {
      Error m;
      m.code = static_cast<ErrorCode>(r.U16());
      m.text = r.String16(kMaxErrorTextBytes);
      return m;
    }
    case MessageType::kUploadBegin: {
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
        *why = fmt::format("chunk_size_bytes {} outside [1, {}]", m.chunk_size_bytes,
                           kMaxChunkBytes);
      }
      return m;
    }
    case MessageType::kUploadChunk: {
      UploadChunk m;
      m.round = r.U64();
      m.offset = r.U64();
      m.bytes = std::string(r.Bytes32(kMaxChunkBytes));
      return m;
    }
    case MessageType::kChunkAck: {
      ChunkAck m;
      m.round = r.U64();
      m.durable_bytes = r.U64();
      return m;
    }
    case MessageType::kModelRequest: return ModelRequest{r.U64()};
    case MessageType::kModel: {
      ModelMsg m;
      m.round = r.U64();
      m.cluster_id = r.I32();
      m.blob = std::string(r.Bytes32(kMaxModelBlobBytes));
      return m;
    }
    case MessageType::kJoin: {
      Join m;
      m.num_samples = r.U64();
      m.embedding = r.FloatArray16(kMaxEmbeddingFloats);
      return m;
    }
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
