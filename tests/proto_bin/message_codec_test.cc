// MessageWriter/MessageReader: round trips, byte-at-a-time feeding, bit flips, replay.
#include "proto_bin/message_codec.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/proto_bin/test_util.h"

namespace fedec::proto {
namespace {

using testing::FeedAll;
using testing::TestKey;

// A pair of codecs as the two ends of an authenticated session.
struct SealedPair {
  SealedPair() {
    writer.StartEncryption(TestKey(1));
    reader.StartEncryption(TestKey(1));
  }
  MessageWriter writer;
  MessageReader reader;
};

std::string RandomBytes(std::mt19937& rng, size_t max_len) {
  std::uniform_int_distribution<size_t> len(0, max_len);
  std::string out(len(rng), '\0');
  for (auto& c : out) c = static_cast<char>(rng() & 0xff);
  // Half the time make it compressible so that the COMPRESSED path is exercised too.
  if (rng() & 1) std::fill(out.begin(), out.begin() + out.size() / 2, 'z');
  return out;
}

std::vector<float> RandomFloats(std::mt19937& rng, size_t max_len) {
  std::uniform_int_distribution<size_t> len(0, max_len);
  std::normal_distribution<float> normal;
  std::vector<float> v(len(rng));
  for (auto& x : v) x = normal(rng);
  return v;
}

Nonce RandomArray(std::mt19937& rng) {
  Nonce n{};
  for (auto& b : n) b = static_cast<uint8_t>(rng());
  return n;
}

// One random valid post-handshake message.
Message RandomMessage(std::mt19937& rng) {
  const std::string id = "robot-" + std::to_string(rng() % 1000);
  switch (rng() % 10) {
    case 0: return Error{static_cast<ErrorCode>(1 + rng() % 11), RandomBytes(rng, 100)};
    case 1: return UploadBegin{rng(), id, rng(), RandomFloats(rng, 512), RandomArray(rng),
                               rng(), static_cast<uint32_t>(1 + rng() % kMaxChunkBytes)};
    case 2: return UploadChunk{rng(), rng(), RandomBytes(rng, 600)};
    case 3: return ChunkAck{rng(), rng()};
    case 4: return ModelRequest{rng()};
    case 5: return ModelMsg{rng(), static_cast<int32_t>(rng() % 5) - 1, RandomBytes(rng, 600)};
    case 6: return Join{rng(), RandomFloats(rng, 512)};
    case 7: return StatusRequest{};
    case 8: return StatusReply{RandomBytes(rng, 300)};
    default: return Heartbeat{(uint64_t(rng()) << 32) | rng()};
  }
}

TEST(MessageCodec, RandomMessagesRoundTripExactly) {
  std::mt19937 rng(7);
  SealedPair pair;
  int mismatches = 0;
  constexpr int kCases = 100000;
  for (int i = 0; i < kCases; ++i) {
    Message m = RandomMessage(rng);
    std::vector<Message> got = FeedAll(pair.reader, pair.writer.Encode(m));
    ASSERT_FALSE(pair.reader.failed()) << pair.reader.status();
    ASSERT_EQ(got.size(), 1u);
    if (!(got[0] == m)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(MessageCodec, HandshakeMessagesRoundTripInPlaintext) {
  MessageWriter writer;
  MessageReader reader;
  std::mt19937 rng(1);
  std::vector<Message> sent = {Hello{1, 1, "r-1.a_B", RandomArray(rng)},
                               Challenge{1, RandomArray(rng)}, Auth{RandomArray(rng)},
                               AuthOk{RandomArray(rng)}, Error{ErrorCode::kBusy, "later"}};
  for (const Message& m : sent) {
    std::vector<Message> got = FeedAll(reader, writer.Encode(m));
    ASSERT_EQ(got.size(), 1u) << reader.status();
    EXPECT_EQ(got[0], m);
  }
}

TEST(MessageCodec, ByteAtATimeDeliveryDecodesAnUpload) {
  SealedPair pair;
  std::mt19937 rng(3);
  std::string stream;
  std::vector<Message> sent;
  for (int i = 0; i < 20; ++i) {
    sent.push_back(RandomMessage(rng));
    stream += pair.writer.Encode(sent.back());
  }
  std::vector<Message> got = FeedAll(pair.reader, stream, /*step=*/1);
  ASSERT_FALSE(pair.reader.failed()) << pair.reader.status();
  EXPECT_EQ(got, sent);
}

TEST(MessageCodec, LargeCompressibleChunkIsCompressedOnTheWire) {
  SealedPair pair;
  UploadChunk chunk{3, 0, std::string(1 << 20, 'a')};
  std::string frame = pair.writer.Encode(chunk);
  EXPECT_LT(frame.size(), 10000u);
  std::vector<Message> got = FeedAll(pair.reader, frame);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<UploadChunk>(got[0]), chunk);
}

// Every single-bit flip anywhere in a sealed frame (header, payload or tag) is rejected:
// the reader fails, or waits for bytes that never come (a flipped length), never yielding
// a message (RELIABILITY.md B4, D2).
TEST(MessageCodec, EveryBitFlipOfEveryMessageTypeIsRejected) {
  std::mt19937 rng(11);
  int accepted = 0, flips = 0;
  for (int type = 0; type < 10; ++type) {
    Message m = RandomMessage(rng);
    MessageWriter writer;
    writer.StartEncryption(TestKey(1));
    const std::string frame = writer.Encode(m);
    const size_t bits = std::min<size_t>(frame.size() * 8, 4096);
    for (size_t bit = 0; bit < bits; ++bit) {
      std::string bad = frame;
      bad[bit / 8] = static_cast<char>(bad[bit / 8] ^ (1 << (bit % 8)));
      MessageReader reader;
      reader.StartEncryption(TestKey(1));
      accepted += static_cast<int>(FeedAll(reader, bad).size());
      ++flips;
    }
  }
  EXPECT_GT(flips, 1000);
  EXPECT_EQ(accepted, 0);
}

TEST(MessageCodec, ReplayedFrameIsRejected) {
  SealedPair pair;
  std::string frame = pair.writer.Encode(Heartbeat{1});
  ASSERT_EQ(FeedAll(pair.reader, frame).size(), 1u);
  EXPECT_TRUE(FeedAll(pair.reader, frame).empty());
  EXPECT_EQ(pair.reader.error_code(), ErrorCode::kUnauthenticated);
}

TEST(MessageCodec, ReorderedFramesAreRejected) {
  SealedPair pair;
  std::string first = pair.writer.Encode(Heartbeat{1});
  std::string second = pair.writer.Encode(Heartbeat{2});
  EXPECT_TRUE(FeedAll(pair.reader, second + first).empty());
  EXPECT_EQ(pair.reader.error_code(), ErrorCode::kUnauthenticated);
}

TEST(MessageCodec, DroppedFrameIsDetectedAtTheNextOne) {
  SealedPair pair;
  pair.writer.Encode(UploadChunk{1, 0, "lost"});
  std::string next = pair.writer.Encode(UploadChunk{1, 4, "next"});
  EXPECT_TRUE(FeedAll(pair.reader, next).empty());
  EXPECT_EQ(pair.reader.error_code(), ErrorCode::kUnauthenticated);
}

TEST(MessageCodec, FrameFromAnotherSessionKeyIsRejected) {
  MessageWriter other;
  other.StartEncryption(TestKey(9));
  SealedPair pair;
  EXPECT_TRUE(FeedAll(pair.reader, other.Encode(Heartbeat{1})).empty());
  EXPECT_EQ(pair.reader.error_code(), ErrorCode::kUnauthenticated);
}

TEST(MessageCodec, ReaderStaysFailedAfterAnError) {
  SealedPair pair;
  FeedAll(pair.reader, std::string(16, 'x'));
  ASSERT_TRUE(pair.reader.failed());
  EXPECT_TRUE(FeedAll(pair.reader, pair.writer.Encode(Heartbeat{1})).empty());
}

}  // namespace
}  // namespace fedec::proto
