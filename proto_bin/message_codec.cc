#include "proto_bin/message_codec.h"

#include <utility>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/zlib_codec.h"

namespace fedec::proto {
namespace {

// Bodies shorter than this are sent uncompressed: zlib cannot win on them.
constexpr size_t kMinCompressBytes = 128;
// Large bodies (chunks of weight blobs, which are zlib streams already) get the fastest
// level; small ones the default.
constexpr size_t kFastCompressBytes = 64 * 1024;
constexpr size_t kSampleBytes = 16 * 1024;

// Large bodies are mostly chunks of weight blobs, which are zlib streams already: deflate
// a sample first and skip the whole body when the sample does not shrink by 10 %.
bool WorthCompressing(const std::string& body) {
  if (body.size() < kMinCompressBytes) return false;
  if (body.size() < kFastCompressBytes) return true;
  const std::string_view sample = std::string_view(body).substr(body.size() / 2, kSampleBytes);
  return Deflate(sample, 1).size() * 10 < sample.size() * 9;
}

}  // namespace

void MessageWriter::StartEncryption(const SessionKey& send_key) {
  cipher_ = std::make_unique<FrameCipher>(send_key);
}

std::string MessageWriter::Encode(const Message& message) {
  const MessageType type = TypeOf(message);
  if (cipher_) {
    CHECK(!IsHandshakeType(type)) << "sending " << MessageTypeName(type) << " after the handshake";
  } else {
    CHECK(IsHandshakeType(type) || type == MessageType::kError)
        << "sending " << MessageTypeName(type) << " before the handshake";
  }
  std::string body = EncodeBody(message);
  CHECK_LE(body.size(), RawLenCap(type)) << MessageTypeName(type);
  FrameHeader header;
  header.type = type;
  header.raw_len = static_cast<uint32_t>(body.size());
  std::string stored;
  if (cipher_ && WorthCompressing(body)) {
    stored = Deflate(body, body.size() >= kFastCompressBytes ? 1 : 6);
    if (stored.size() < body.size()) {
      header.flags |= kFlagCompressed;
    } else {
      stored.clear();
    }
  }
  std::string_view plain = (header.flags & kFlagCompressed) ? stored : body;
  std::string out;
  if (!cipher_) {
    header.payload_len = static_cast<uint32_t>(plain.size());
    AppendFrameHeader(header, &out);
    out.append(plain);
    return out;
  }
  header.flags |= kFlagEncrypted;
  header.payload_len = static_cast<uint32_t>(plain.size() + kAeadTagBytes);
  out.reserve(kFrameHeaderBytes + header.payload_len);
  AppendFrameHeader(header, &out);
  std::string header_bytes = out;
  cipher_->Seal(header_bytes, plain, &out);
  return out;
}

void MessageReader::StartEncryption(const SessionKey& receive_key) {
  cipher_ = std::make_unique<FrameCipher>(receive_key);
  decoder_.set_authenticated(true);
}

StatusOr<size_t> MessageReader::Feed(std::string_view bytes) {
  if (failed()) return status_;
  if (message_) return size_t{0};  // The owner has not taken the last message yet.
  const size_t used = decoder_.Feed(bytes);
  if (decoder_.failed()) {
    return Fail(decoder_.error().code, ErrorCodeToStatus(decoder_.error().code,
                                                         decoder_.error().reason));
  }
  if (decoder_.has_frame()) {
    Status s = Process(decoder_.TakeFrame());
    if (!s.ok()) return s;
  }
  return used;
}

std::optional<Message> MessageReader::TakeMessage() {
  std::optional<Message> out = std::move(message_);
  message_.reset();
  return out;
}

Status MessageReader::Fail(ErrorCode code, const Status& status) {
  error_code_ = code;
  status_ = status;
  return status_;
}

Status MessageReader::Process(Frame frame) {
  const std::string name = MessageTypeName(frame.header.type);
  std::string plain;
  if (cipher_) {
    StatusOr<std::string> opened = cipher_->Open(frame.header_bytes, frame.payload);
    if (!opened.ok()) {
      return Fail(ErrorCode::kUnauthenticated, opened.status().WithContext(name));
    }
    plain = std::move(opened).value();
  } else {
    plain = std::move(frame.payload);
  }
  std::string body;
  if (frame.header.flags & kFlagCompressed) {
    StatusOr<std::string> inflated = InflateExact(plain, frame.header.raw_len);
    if (!inflated.ok()) return Fail(ErrorCode::kBadPayload, inflated.status().WithContext(name));
    body = std::move(inflated).value();
  } else {
    body = std::move(plain);
  }
  StatusOr<Message> message = DecodeBody(frame.header.type, body);
  if (!message.ok()) return Fail(ErrorCode::kBadPayload, message.status());
  message_ = std::move(message).value();
  return OkStatus();
}

}  // namespace fedec::proto
