// The malformed-frame table of RELIABILITY.md section A, one test per case, against the
// receive pipeline (MessageReader). Each test checks the wire error the receiver answers
// with and, where the case is about sizes, that no payload byte was buffered.
#include <gtest/gtest.h>

#include <random>

#include "proto_bin/message_codec.h"
#include "proto_bin/zlib_codec.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::proto {
namespace {

using testing::FeedAll;
using testing::Header;
using testing::SealedFrame;
using testing::TestKey;

struct Outcome {
  bool failed;
  ErrorCode code;
  size_t messages;
  size_t buffered;
};

Outcome Feed(MessageReader& reader, std::string_view bytes) {
  size_t n = FeedAll(reader, bytes).size();
  return {reader.failed(), reader.failed() ? reader.error_code() : ErrorCode::kProtocol, n,
          reader.buffered_bytes()};
}

Outcome FeedPlain(std::string_view bytes) {
  MessageReader reader;
  return Feed(reader, bytes);
}

Outcome FeedSealed(std::string_view bytes) {
  MessageReader reader;
  reader.StartEncryption(TestKey(1));
  return Feed(reader, bytes);
}

void ExpectRejected(const Outcome& o, ErrorCode code) {
  EXPECT_TRUE(o.failed);
  EXPECT_EQ(o.code, code) << ErrorCodeName(o.code);
  EXPECT_EQ(o.messages, 0u);
}

// A1: oversized declared lengths are refused at the header, before any payload byte.
TEST(MalformedFrame, A1_PayloadLenCapPlusOneIsTooLargeAtTheHeader) {
  const uint32_t cap = RawLenCap(MessageType::kUploadChunk);
  Outcome o = FeedSealed(Header(MessageType::kUploadChunk, kFlagEncrypted,
                                cap + kAeadTagBytes + 1, cap) + std::string(100, 'x'));
  ExpectRejected(o, ErrorCode::kTooLarge);
  EXPECT_EQ(o.buffered, kFrameHeaderBytes);
}

TEST(MalformedFrame, A1_PayloadLenTwoToThe31IsTooLarge) {
  ExpectRejected(FeedSealed(Header(MessageType::kModel, kFlagEncrypted, 1u << 31, 100)),
                 ErrorCode::kTooLarge);
}

TEST(MalformedFrame, A1_PayloadLenTwoToThe32MinusOneIsTooLarge) {
  ExpectRejected(FeedSealed(Header(MessageType::kModel, kFlagEncrypted, 0xffffffffu, 100)),
                 ErrorCode::kTooLarge);
}

TEST(MalformedFrame, A1_RawLenAboveCapIsTooLarge) {
  ExpectRejected(FeedSealed(Header(MessageType::kJoin, kFlagEncrypted | kFlagCompressed, 100,
                                   RawLenCap(MessageType::kJoin) + 1)),
                 ErrorCode::kTooLarge);
}

// A2: foreign protocols and noise are refused within the first 16 bytes.
TEST(MalformedFrame, A2_HttpRequestIsAProtocolError) {
  ExpectRejected(FeedPlain("GET / HTTP/1.1\r\nHost: fedec\r\n\r\n"), ErrorCode::kProtocol);
}

TEST(MalformedFrame, A2_TlsClientHelloIsAProtocolError) {
  ExpectRejected(FeedPlain(testing::Unhex("160301020001000200" "0303" + std::string(64, 'a'))),
                 ErrorCode::kProtocol);
}

TEST(MalformedFrame, A2_FourKiBOfZerosIsAProtocolError) {
  Outcome o = FeedPlain(std::string(4096, '\0'));
  ExpectRejected(o, ErrorCode::kProtocol);
  EXPECT_LE(o.buffered, kFrameHeaderBytes);
}

TEST(MalformedFrame, A2_RandomBytesAreAProtocolError) {
  std::mt19937 rng(5);
  std::string noise(4096, '\0');
  for (auto& c : noise) c = static_cast<char>(rng());
  ExpectRejected(FeedPlain(noise), ErrorCode::kProtocol);
}

// A3: version skew, unknown types and reserved bits.
TEST(MalformedFrame, A3_OlderMajorVersionIsUnsupported) {
  ExpectRejected(FeedPlain(Header(MessageType::kHello, 0, 38, 38, /*version=*/0)),
                 ErrorCode::kVersionUnsupported);
}

TEST(MalformedFrame, A3_NewerMajorVersionIsUnsupported) {
  ExpectRejected(FeedPlain(Header(MessageType::kHello, 0, 38, 38, /*version=*/2)),
                 ErrorCode::kVersionUnsupported);
}

TEST(MalformedFrame, A3_UnknownTypeIsAProtocolError) {
  ExpectRejected(FeedPlain(Header(static_cast<MessageType>(0x7f), 0, 0, 0)), ErrorCode::kProtocol);
}

TEST(MalformedFrame, A3_ReservedFlagBitsAreAProtocolError) {
  ExpectRejected(FeedSealed(Header(MessageType::kHeartbeat, kFlagEncrypted | 0x80, 24, 8)),
                 ErrorCode::kProtocol);
}

// A4: truncation leaves the reader mid-frame (the session reports it at EOF) and yields
// nothing; a valid frame split anywhere decodes.
TEST(MalformedFrame, A4_EofMidHeaderYieldsNothing) {
  MessageWriter writer;
  std::string frame = writer.Encode(Error{ErrorCode::kBusy, "x"});
  MessageReader reader;
  EXPECT_TRUE(FeedAll(reader, frame.substr(0, 7)).empty());
  EXPECT_TRUE(reader.mid_frame());
  EXPECT_FALSE(reader.failed());
}

TEST(MalformedFrame, A4_EofMidPayloadYieldsNothing) {
  MessageWriter writer;
  writer.StartEncryption(TestKey(1));
  std::string frame = writer.Encode(UploadChunk{1, 0, std::string(300, 'q')});
  MessageReader reader;
  reader.StartEncryption(TestKey(1));
  EXPECT_TRUE(FeedAll(reader, frame.substr(0, frame.size() - 1)).empty());
  EXPECT_TRUE(reader.mid_frame());
}

TEST(MalformedFrame, A4_ValidFrameSplitAtEveryOffsetDecodes) {
  MessageWriter writer;
  writer.StartEncryption(TestKey(1));
  const std::string frame = writer.Encode(UploadChunk{1, 0, std::string(64, 'q')});
  for (size_t split = 0; split <= frame.size(); ++split) {
    MessageReader reader;
    reader.StartEncryption(TestKey(1));
    std::vector<Message> got = FeedAll(reader, frame.substr(0, split));
    auto rest = FeedAll(reader, frame.substr(split));
    got.insert(got.end(), rest.begin(), rest.end());
    ASSERT_EQ(got.size(), 1u) << split;
  }
}

// A5: a good frame, then garbage: the desync is caught at the next header.
TEST(MalformedFrame, A5_GarbageAfterAValidFrameIsAProtocolError) {
  MessageWriter writer;
  std::string stream = writer.Encode(Error{ErrorCode::kBusy, "ok"}) + std::string(1024, '\x55');
  MessageReader reader;
  EXPECT_EQ(FeedAll(reader, stream).size(), 1u);
  EXPECT_TRUE(reader.failed());
  EXPECT_EQ(reader.error_code(), ErrorCode::kProtocol);
}

// A6: zip bombs stop at the declared size.
TEST(MalformedFrame, A6_BombInflatingPastRawLenIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string bomb = Deflate(std::string(16 << 20, '\0'), 9);  // ~1000:1.
  ASSERT_LT(bomb.size(), RawLenCap(MessageType::kUploadChunk));
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kUploadChunk, kFlagCompressed, bomb,
                                        RawLenCap(MessageType::kUploadChunk))),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, A6_EmbeddingFrameInflatingPast2048BytesIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string bomb = Deflate(std::string(1 << 20, '\0'), 9);
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kJoin, kFlagCompressed, bomb, 2048 + 10)),
                 ErrorCode::kBadPayload);
}

// A7: raw_len that does not match what the stream inflates to.
TEST(MalformedFrame, A7_InflatesToRawLenMinusOneIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string body = EncodeBody(StatusReply{std::string(500, 'j')});
  std::string z = Deflate(body);
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kStatusReply, kFlagCompressed, z,
                                        static_cast<uint32_t>(body.size() + 1))),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, A7_InflatesToRawLenPlusOneIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string body = EncodeBody(StatusReply{std::string(500, 'j')});
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kStatusReply, kFlagCompressed,
                                        Deflate(body), static_cast<uint32_t>(body.size() - 1))),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, A7_TrailingBytesAfterStreamEndAreBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string body = EncodeBody(StatusReply{std::string(500, 'j')});
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kStatusReply, kFlagCompressed,
                                        Deflate(body) + "tail", static_cast<uint32_t>(body.size()))),
                 ErrorCode::kBadPayload);
}

// A8 is the daemon's pre-auth deadline (tested in session_test); A9: pre-auth size cap.
TEST(MalformedFrame, A9_FrameOverOneKiBBeforeAuthIsTooLargeWithNothingBuffered) {
  Outcome o = FeedPlain(Header(MessageType::kHello, 0, 2000, 2000) + std::string(2000, 'h'));
  ExpectRejected(o, ErrorCode::kTooLarge);
  EXPECT_EQ(o.buffered, kFrameHeaderBytes);
}

TEST(MalformedFrame, DataMessageBeforeAuthIsUnauthenticated) {
  ExpectRejected(FeedPlain(Header(MessageType::kUploadChunk, 0, 20, 20)),
                 ErrorCode::kUnauthenticated);
}

TEST(MalformedFrame, CompressedFrameBeforeAuthIsAProtocolError) {
  ExpectRejected(FeedPlain(Header(MessageType::kHello, kFlagCompressed, 20, 38)),
                 ErrorCode::kProtocol);
}

TEST(MalformedFrame, PlaintextFrameAfterAuthIsAProtocolError) {
  ExpectRejected(FeedSealed(Header(MessageType::kHeartbeat, 0, 8, 8)), ErrorCode::kProtocol);
}

TEST(MalformedFrame, HandshakeFrameAfterAuthIsAProtocolError) {
  ExpectRejected(FeedSealed(Header(MessageType::kHello, kFlagEncrypted, 54, 38)),
                 ErrorCode::kProtocol);
}

TEST(MalformedFrame, UncompressedLengthMismatchIsAProtocolError) {
  ExpectRejected(FeedSealed(Header(MessageType::kHeartbeat, kFlagEncrypted, 24, 9)),
                 ErrorCode::kProtocol);
}

TEST(MalformedFrame, BadTagIsUnauthenticated) {
  MessageWriter writer;
  writer.StartEncryption(TestKey(1));
  std::string frame = writer.Encode(Heartbeat{5});
  frame.back() = static_cast<char>(frame.back() ^ 1);
  ExpectRejected(FeedSealed(frame), ErrorCode::kUnauthenticated);
}

TEST(MalformedFrame, TrailingBytesInBodyAreBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string body = EncodeBody(Heartbeat{1}) + "x";
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kHeartbeat, 0, body,
                                        static_cast<uint32_t>(body.size()))),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, ShortBodyIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kChunkAck, 0, "abc", 3)),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, FieldLengthOverItsLimitIsBadPayload) {
  FrameCipher cipher(TestKey(1));
  std::string body;
  body = EncodeBody(Join{1, {}});
  body[8] = static_cast<char>(0x01);  // embedding count 513 > 512 ...
  body[9] = static_cast<char>(0x02);
  body += std::string(513 * 4, '\0');
  ExpectRejected(FeedSealed(SealedFrame(cipher, MessageType::kJoin, 0, body,
                                        static_cast<uint32_t>(body.size()))),
                 ErrorCode::kBadPayload);
}

TEST(MalformedFrame, InvalidRobotIdInHelloIsBadPayload) {
  std::string body = EncodeBody(Hello{1, 1, "ok", {}});
  body[4] = '/';
  ExpectRejected(FeedPlain(Header(MessageType::kHello, 0, uint32_t(body.size()),
                                  uint32_t(body.size())) + body),
                 ErrorCode::kBadPayload);
}

}  // namespace
}  // namespace fedec::proto
