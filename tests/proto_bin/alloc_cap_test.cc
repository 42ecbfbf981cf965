// RELIABILITY.md A1 and A6 with a malloc hook (largest_allocation.h) instead of RSS: a
// declared length above its type's cap (cap + 1, 2^31, 2^32 - 1, raw_len > cap) makes
// neither the frame decoder nor a live authenticated server session allocate anything
// near it; a length within the cap buffers only the bytes that actually arrived; a zip
// bomb inflates into a buffer of its declared raw_len and no further. The largest
// request seen is printed for docs/reliability.md's table.
#include <sys/socket.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "proto_bin/frame.h"
#include "proto_bin/frame_decoder.h"
#include "proto_bin/session.h"
#include "proto_bin/zlib_codec.h"
#include "tests/proto_bin/largest_allocation.h"
#include "tests/reliability/raw_wire.h"

namespace fedec::proto {
namespace {

using fedec::testing::AllocationWatch;
using std::chrono::milliseconds;

constexpr uint32_t kTag = static_cast<uint32_t>(kAeadTagBytes);

std::string Header(MessageType type, uint16_t flags, uint32_t payload_len, uint32_t raw_len) {
  return reliability::FrameHeaderBytes(kProtocolVersion, static_cast<uint8_t>(type), flags,
                                       payload_len, raw_len);
}

struct Oversized {
  std::string name;
  MessageType type;
  uint32_t payload_len, raw_len;
  uint32_t cap;  // What the frame may hold at most, in this phase.
};

// Every type after authentication, each with payload_len cap + tag + 1, 2^31, 2^32 - 1
// and raw_len cap + 1.
std::vector<Oversized> PostAuthCases() {
  std::vector<Oversized> out;
  for (MessageType t : {MessageType::kError, MessageType::kUploadBegin, MessageType::kUploadChunk,
                        MessageType::kChunkAck, MessageType::kModelRequest, MessageType::kModel,
                        MessageType::kJoin, MessageType::kStatusRequest, MessageType::kStatusReply,
                        MessageType::kHeartbeat}) {
    const uint32_t cap = RawLenCap(t);
    const std::string n = std::to_string(static_cast<int>(t));
    out.push_back({"type " + n + " payload cap+1", t, cap + kTag + 1, cap, cap});
    out.push_back({"type " + n + " payload 2^31", t, 1u << 31, cap, cap});
    out.push_back({"type " + n + " payload 2^32-1", t, 0xffffffffu, cap, cap});
    out.push_back({"type " + n + " raw_len cap+1", t, 64, cap + 1, cap});
  }
  return out;
}

// The hook is live: without it every bound below would pass with a largest of 0.
TEST(AllocationCap, TheHookSeesNewStringAndMalloc) {
  AllocationWatch watch;
  auto bytes = std::make_unique<char[]>(3 << 20);
  std::string text(1 << 20, 'x');
  static void* volatile sink;  // Keeps the compiler from eliding the pair.
  sink = std::malloc(5 << 20);
  std::free(sink);
  EXPECT_GE(watch.largest_bytes(), size_t{5} << 20);
  EXPECT_GE(watch.calls(), 3u);
  EXPECT_GE(watch.total_bytes(), size_t{9} << 20);
  bytes[0] = text[0];
}

TEST(AllocationCap, DecoderAllocatesNothingNearAnOversizedDeclaredLength) {
  size_t largest = 0;
  std::vector<Oversized> cases = PostAuthCases();
  for (uint32_t len : {kPreAuthMaxFrameBytes - 15u, 1u << 31, 0xffffffffu}) {
    cases.push_back({"HELLO pre-auth payload " + std::to_string(len), MessageType::kHello, len,
                     64, kPreAuthMaxFrameBytes});
  }
  cases.push_back({"HELLO pre-auth raw_len cap+1", MessageType::kHello, 16,
                   RawLenCap(MessageType::kHello) + 1, kPreAuthMaxFrameBytes});
  for (const Oversized& c : cases) {
    const bool post_auth = c.type != MessageType::kHello;
    const std::string header =
        Header(c.type, post_auth ? kFlagEncrypted : 0, c.payload_len, c.raw_len);
    const std::string stream = header + std::string(4096, 'x');  // Bytes after the header.
    FrameDecoder decoder;
    decoder.set_authenticated(post_auth);
    AllocationWatch watch;
    decoder.Feed(stream);
    EXPECT_TRUE(decoder.failed()) << c.name;
    if (decoder.failed()) {
      EXPECT_EQ(decoder.error().code, ErrorCode::kTooLarge) << c.name;
    }
    // The only allocation is the verdict's reason text (tens of bytes; more than the
    // 32 B cap of the smallest types).
    EXPECT_LE(watch.largest_bytes(), std::max<size_t>(c.cap, 256)) << c.name;
    EXPECT_LE(decoder.buffered_bytes(), kFrameHeaderBytes) << c.name;  // No payload byte.
    largest = std::max(largest, watch.largest_bytes());
  }
  std::printf("A1 decoder: %zu oversized headers, largest allocation while judging them %zu B\n",
              cases.size(), largest);
}

// The decoder's payload buffer runs at most this far ahead of the bytes that arrived
// (frame_decoder.cc), and the session reads the socket into a buffer of this size
// (session.cc); +1 for std::string's terminator.
constexpr size_t kAheadBytes = 64 * 1024 + 1;

// A chunk may declare 4 MiB: the decoder's buffer follows the bytes that arrive, so a
// peer that declares the cap and sends 1 000 bytes makes it reserve the first 64 KiB
// step, and 300 KiB make it hold about twice that (string growth), never the 4 MiB.
TEST(AllocationCap, DecoderBufferGrowsOnlyWithTheBytesThatArrive) {
  const uint32_t cap = RawLenCap(MessageType::kUploadChunk);
  FrameDecoder decoder;
  decoder.set_authenticated(true);
  const std::string header = Header(MessageType::kUploadChunk, kFlagEncrypted, cap + kTag, cap);
  AllocationWatch watch;
  decoder.Feed(header);
  for (int i = 0; i < 10; ++i) decoder.Feed(std::string(100, 'x'));
  EXPECT_FALSE(decoder.failed());
  EXPECT_EQ(decoder.buffered_bytes(), 1000u + kFrameHeaderBytes);
  EXPECT_LE(watch.largest_bytes(), kAheadBytes) << "declared " << cap + kTag << " bytes";
  const size_t after_1000 = watch.largest_bytes();
  for (int i = 0; i < 299; ++i) decoder.Feed(std::string(1024, 'x'));
  EXPECT_FALSE(decoder.failed());
  EXPECT_LE(watch.largest_bytes(), 2 * 300 * 1024 + 1);
  std::printf("A1 decoder: %u B declared; largest allocation %zu B after 1 000 B sent, %zu B "
              "after 300 KiB\n", cap + kTag, after_1000, watch.largest_bytes());
}

Psk TestPsk() {
  Psk k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(0x30 + i);
  return k;
}

// Runs a server session on one end of a socketpair and an authenticated raw robot on the
// other; the frame `make_frame` builds (after the handshake, so that it can seal with the
// session key, and before the watch, so that the robot's own work is not counted) is
// written. Returns the largest allocation from the write until the server's Receive gave
// up, and fills `error` with the Status it gave up with.
size_t LargestAllocationServing(
    const std::function<std::string(reliability::RawConnection&)>& make_frame, Status* error) {
  int fds[2];
  CHECK_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
  std::atomic<bool> authenticated{false};
  Status result;
  std::thread server([&] {
    KeyLookup keys = [](const std::string&) -> StatusOr<Psk> { return TestPsk(); };
    SessionOptions options;
    options.io_timeout = milliseconds(2000);
    StatusOr<ServerSession> session = ServerSession::Accept(net::Socket(fds[0], "robot"), keys, options);
    authenticated = session.ok();
    if (!session.ok()) {
      result = session.status();
      return;
    }
    while (true) {
      StatusOr<Message> m = session->Receive();
      if (!m.ok()) {
        result = m.status();
        return;
      }
    }
  });
  reliability::RawConnection robot = reliability::RawConnection::Over(net::Socket(fds[1], "server"));
  CHECK(robot.Handshake("r1", TestPsk()).ok());
  while (!authenticated.load()) std::this_thread::yield();
  const std::string frame = make_frame(robot);
  size_t largest = 0;
  {
    AllocationWatch watch;
    (void)robot.Write(frame);
    server.join();
    largest = watch.largest_bytes();
  }
  robot.socket().Close();
  *error = result;
  return largest;
}

// The session, after authentication, against oversized declared lengths: closed with
// RESOURCE_EXHAUSTED (ERR_TOO_LARGE), no allocation anywhere near the declared length.
TEST(AllocationCap, LiveSessionAllocatesNothingNearAnOversizedDeclaredLength) {
  size_t largest = 0;
  int probes = 0;
  for (const Oversized& c : PostAuthCases()) {
    if (c.type != MessageType::kUploadChunk && c.type != MessageType::kJoin &&
        c.type != MessageType::kUploadBegin) {
      continue;  // The robot's own upload types; the decoder test covers every type.
    }
    const std::string frame = Header(c.type, kFlagEncrypted, c.payload_len, c.raw_len) +
                              std::string(64 * 1024, 'x');
    Status error;
    const size_t bytes =
        LargestAllocationServing([&frame](reliability::RawConnection&) { return frame; }, &error);
    EXPECT_EQ(error.code(), StatusCode::kResourceExhausted) << c.name << ": " << error;
    EXPECT_LE(bytes, std::max<size_t>(c.cap, kAheadBytes)) << c.name;
    largest = std::max(largest, bytes);
    ++probes;
  }
  std::printf("A1 session: %d oversized frames after authentication (declaring up to 4 GiB), "
              "largest allocation %zu B from the write to the close (the 64 KiB socket read "
              "buffer)\n", probes, largest);
}

// A6: a chunk declaring raw_len 1 MiB whose body inflates to 64 MiB of zeros. The inflate
// output is the declared raw_len, never more; nothing of 64 MiB is ever requested.
TEST(AllocationCap, LiveSessionInflatesABombIntoItsDeclaredRawLenOnly) {
  const uint32_t raw_len = 1 << 20;
  const std::string bomb = Deflate(std::string(64u << 20, '\0'), 9);
  Status result;
  const size_t largest = LargestAllocationServing(
      [&](reliability::RawConnection& robot) {
        return robot.SealFrame(MessageType::kUploadChunk, kFlagCompressed, bomb, raw_len);
      },
      &result);
  EXPECT_FALSE(result.ok());
  EXPECT_LE(largest, raw_len + 64 * 1024) << result;
  std::printf("A6 session: %zu B bomb inflating to 64 MiB, declared raw_len %u: rejected (%s), "
              "largest allocation %zu B\n", bomb.size(), raw_len, result.ToString().c_str(), largest);
}

}  // namespace
}  // namespace fedec::proto
