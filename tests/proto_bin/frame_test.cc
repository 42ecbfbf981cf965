// Golden frames: the byte-exact encodings PROTOCOL.md specifies.
#include "proto_bin/frame.h"

#include <gtest/gtest.h>

#include "proto_bin/message_codec.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::proto {
namespace {

using testing::Hex;

constexpr char kGoldenHeartbeatPayloadHex[] =
    "9d018ac2e88be718"           // ciphertext of 0807060504030201
    "c3573bcc879ddae184474e4217fdefbc";

Nonce CountingNonce(uint8_t start) {
  Nonce n{};
  for (size_t i = 0; i < n.size(); ++i) n[i] = static_cast<uint8_t>(start + i);
  return n;
}

TEST(GoldenFrame, HelloIsByteExact) {
  MessageWriter writer;
  std::string frame = writer.Encode(Hello{1, 1, "r1", CountingNonce(0)});
  EXPECT_EQ(Hex(frame),
            "46444543"  // "FDEC"
            "01"        // version 1
            "01"        // HELLO
            "0000"      // flags
            "26000000"  // payload_len 38
            "26000000"  // raw_len 38
            "0101"      // min_version 1, max_version 1
            "0200" "7231"  // robot_id "r1"
            "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f");
}

TEST(GoldenFrame, ChallengeAuthAuthOkAreByteExact) {
  MessageWriter writer;
  const std::string nonce = "202122232425262728292a2b2c2d2e2f303132333435363738393a3b3c3d3e3f";
  EXPECT_EQ(Hex(writer.Encode(Challenge{1, CountingNonce(0x20)})),
            "46444543" "01" "02" "0000" "21000000" "21000000" "01" + nonce);
  const Proof proof = CountingNonce(0x20);
  EXPECT_EQ(Hex(writer.Encode(Auth{proof})),
            "46444543" "01" "03" "0000" "20000000" "20000000" + nonce);
  EXPECT_EQ(Hex(writer.Encode(AuthOk{proof})),
            "46444543" "01" "04" "0000" "20000000" "20000000" + nonce);
}

TEST(GoldenFrame, ErrorIsByteExact) {
  MessageWriter writer;
  EXPECT_EQ(Hex(writer.Encode(Error{ErrorCode::kTooLarge, "big"})),
            "46444543" "01" "05" "0000" "07000000" "07000000"
            "0300"         // ERR_TOO_LARGE
            "0300" "626967");
}

TEST(GoldenFrame, EncryptedHeartbeatIsByteExact) {
  MessageWriter writer;
  writer.StartEncryption(testing::TestKey());
  std::string frame = writer.Encode(Heartbeat{0x0102030405060708});
  // Header: ENCRYPTED, payload = 8 body bytes + 16 tag bytes, raw_len 8.
  EXPECT_EQ(Hex(frame.substr(0, 16)), "46444543" "01" "50" "0200" "18000000" "08000000");
  // The sealed payload under key 00..1f, frame counter 0 (regression vector of
  // libsodium's XChaCha20-Poly1305-IETF; PROTOCOL.md §8 lists it too).
  EXPECT_EQ(Hex(frame.substr(16)), kGoldenHeartbeatPayloadHex);
}

TEST(FrameHeader, RoundTripsEveryField) {
  FrameHeader h{1, MessageType::kModel, kFlagCompressed | kFlagEncrypted, 0xdeadbeef, 0x01020304};
  std::string bytes;
  AppendFrameHeader(h, &bytes);
  ASSERT_EQ(bytes.size(), kFrameHeaderBytes);
  EXPECT_EQ(ParseFrameHeaderFields(bytes), h);
}

TEST(FrameHeader, CapsAreStricterBeforeAuthentication) {
  for (MessageType t : {MessageType::kHello, MessageType::kChallenge, MessageType::kAuth,
                        MessageType::kAuthOk, MessageType::kError}) {
    EXPECT_LE(RawLenCap(t) + kFrameHeaderBytes, kPreAuthMaxFrameBytes + 16) << MessageTypeName(t);
  }
  EXPECT_GE(RawLenCap(MessageType::kUploadChunk), 4u * 1024 * 1024);
}

}  // namespace
}  // namespace fedec::proto
