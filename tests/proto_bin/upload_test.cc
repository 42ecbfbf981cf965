// SendUpload over loopback against a scripted server: resume from the durable offset,
// a window of chunks ahead of their ACKs, resuming after a reset mid-window, server errors
// and contradictory or out-of-order ACKs.
#include "proto_bin/upload.h"

#include <gtest/gtest.h>

#include <functional>
#include <thread>

#include "proto_bin/blob_format.h"

namespace fedec::proto {
namespace {

using std::chrono::milliseconds;

Psk Key() {
  Psk k{};
  k.fill(7);
  return k;
}

// Runs `script` on the server side of one authenticated connection while the test body
// drives the robot side.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::function<void(ServerSession&)> script) {
    StatusOr<net::Listener> l = net::Listener::Bind({"127.0.0.1", 0});
    CHECK_OK(l.status());
    listener_ = std::move(*l);
    thread_ = std::thread([this, script] {
      StatusOr<net::Socket> s = listener_.Accept(milliseconds(2000));
      if (!s.ok()) return;
      StatusOr<ServerSession> session = ServerSession::Accept(
          std::move(*s), [](const std::string&) -> StatusOr<Psk> { return Key(); });
      if (session.ok()) script(*session);
    });
  }
  ~ScriptedServer() { thread_.join(); }
  ClientSession Connect() {
    StatusOr<ClientSession> c =
        ClientSession::Connect({"127.0.0.1", listener_.port()}, "r1", Key());
    CHECK_OK(c.status());
    return std::move(*c);
  }

 private:
  net::Listener listener_;
  std::thread thread_;
};

std::string Blob(size_t n) {
  std::string b(n, '\0');
  for (size_t i = 0; i < n; ++i) b[i] = static_cast<char>(i * 131 + 7);
  return b;
}

// Reads the robot's chunks in flight until its ERROR{ERR_PROTOCOL} (closing earlier would
// reset the connection under the robot's window and fail its sends instead).
void DrainUntilTheRobotAborts(ServerSession& s) {
  while (true) {
    StatusOr<Message> m = s.Receive();
    if (!m.ok()) break;
    if (auto* e = std::get_if<Error>(&*m)) {
      EXPECT_EQ(e->code, ErrorCode::kProtocol);
      break;
    }
  }
}

TEST(Upload, ResumesFromTheServersDurableOffsetAndSendsTheRest) {
  const std::string blob = Blob(10000);
  const UploadBegin begin = MakeUploadBegin(5, "r1", 42, {0.5f, 1.5f}, blob, 3000);
  std::string received;
  ScriptedServer server([&](ServerSession& s) {
    StatusOr<Message> m = s.Receive();
    ASSERT_TRUE(m.ok());
    ASSERT_EQ(std::get<UploadBegin>(*m), begin);
    received = blob.substr(0, 3000);  // Held durably from an earlier connection.
    ASSERT_TRUE(s.Send(ChunkAck{5, 3000}).ok());
    while (received.size() < blob.size()) {
      StatusOr<Message> c = s.Receive();
      ASSERT_TRUE(c.ok()) << c.status();
      const auto& chunk = std::get<UploadChunk>(*c);
      ASSERT_EQ(chunk.offset, received.size());
      received += chunk.bytes;
      ASSERT_TRUE(s.Send(ChunkAck{5, received.size()}).ok());
    }
  });
  ClientSession client = server.Connect();
  std::vector<uint64_t> progress;
  StatusOr<UploadResult> r =
      SendUpload(client, begin, blob, [&](uint64_t d, uint64_t) { progress.push_back(d); });
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->resumed_from_bytes, 3000u);
  EXPECT_EQ(r->sent_bytes, 7000u);
  EXPECT_EQ(progress, (std::vector<uint64_t>{3000, 6000, 9000, 10000}));
  EXPECT_EQ(Sha256Of(received), begin.blob_sha256);
}

TEST(Upload, AlreadyCommittedUploadSendsNoChunk) {
  const std::string blob = Blob(500);
  const UploadBegin begin = MakeUploadBegin(2, "r1", 1, {}, blob, 100);
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{2, 500}).ok());  // The ACK was lost last time.
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, begin, blob);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->sent_bytes, 0u);
}

TEST(Upload, StaleRoundErrorBecomesFailedPrecondition) {
  const std::string blob = Blob(500);
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    s.Abort(ErrorCode::kStaleRound, "round 3 is open");
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, MakeUploadBegin(2, "r1", 1, {}, blob, 100), blob);
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status();
}

TEST(Upload, AckThatSkipsBytesIsAProtocolError) {
  const std::string blob = Blob(500);
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{2, 0}).ok());
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{2, 450}).ok());  // Claims more than was sent.
    DrainUntilTheRobotAborts(s);
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, MakeUploadBegin(2, "r1", 1, {}, blob, 100), blob);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status();
}

TEST(Upload, AckForAnotherRoundIsAProtocolError) {
  const std::string blob = Blob(500);
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{9, 0}).ok());
    (void)s.Receive();
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, MakeUploadBegin(2, "r1", 1, {}, blob, 100), blob);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status();
}

// Receives chunks until `bytes` end at `end`; appends them to `received`.
void ReceiveChunksUpTo(ServerSession& s, uint64_t end, std::string* received) {
  while (received->size() < end) {
    StatusOr<Message> c = s.Receive();
    ASSERT_TRUE(c.ok()) << c.status();
    const auto& chunk = std::get<UploadChunk>(*c);
    ASSERT_EQ(chunk.offset, received->size());
    *received += chunk.bytes;
  }
}

TEST(Upload, SendsAWindowOfChunksBeforeTheFirstAck) {
  const std::string blob = Blob(1000);
  const UploadBegin begin = MakeUploadBegin(3, "r1", 1, {}, blob, 100);
  std::string received;
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{3, 0}).ok());
    // A stop-and-wait robot would wait here for the first ACK, and this receive would
    // time out: the three chunks arrive only if they were sent ahead of their ACKs.
    ReceiveChunksUpTo(s, 300, &received);
    for (uint64_t end = 100; end <= 1000; end += 100) {
      ASSERT_TRUE(s.Send(ChunkAck{3, end}).ok());
      if (end + 200 < 1000) ReceiveChunksUpTo(s, end + 300, &received);
    }
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, begin, blob, nullptr, UploadOptions{3});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->sent_bytes, 1000u);
  EXPECT_EQ(Sha256Of(received), begin.blob_sha256);
}

TEST(Upload, ResumesAtTheDurableOffsetAfterAResetMidWindow) {
  const std::string blob = Blob(1000);
  const UploadBegin begin = MakeUploadBegin(4, "r1", 1, {}, blob, 100);
  std::string durable;  // What the server holds on disk across the two connections.
  {
    ScriptedServer first([&](ServerSession& s) {
      ASSERT_TRUE(s.Receive().ok());
      ASSERT_TRUE(s.Send(ChunkAck{4, 0}).ok());
      std::string window;
      ReceiveChunksUpTo(s, 300, &window);  // Three chunks in flight...
      durable = window.substr(0, 100);
      ASSERT_TRUE(s.Send(ChunkAck{4, 100}).ok());  // ... only the first one made durable,
      s.Close();                                   // then the connection resets.
    });
    ClientSession client = first.Connect();
    StatusOr<UploadResult> r = SendUpload(client, begin, blob, nullptr, UploadOptions{4});
    EXPECT_FALSE(r.ok());
  }
  std::vector<uint64_t> offsets;
  ScriptedServer second([&](ServerSession& s) {
    StatusOr<Message> m = s.Receive();
    ASSERT_TRUE(m.ok());
    ASSERT_EQ(std::get<UploadBegin>(*m), begin);
    ASSERT_TRUE(s.Send(ChunkAck{4, durable.size()}).ok());
    while (durable.size() < blob.size()) {
      StatusOr<Message> c = s.Receive();
      ASSERT_TRUE(c.ok()) << c.status();
      const auto& chunk = std::get<UploadChunk>(*c);
      offsets.push_back(chunk.offset);
      ASSERT_EQ(chunk.offset, durable.size());
      durable += chunk.bytes;
      ASSERT_TRUE(s.Send(ChunkAck{4, durable.size()}).ok());
    }
  });
  ClientSession client = second.Connect();
  StatusOr<UploadResult> r = SendUpload(client, begin, blob, nullptr, UploadOptions{4});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->resumed_from_bytes, 100u);
  EXPECT_EQ(r->sent_bytes, 900u);
  EXPECT_EQ(offsets.front(), 100u);  // The window's unacknowledged chunks are sent again.
  EXPECT_EQ(Sha256Of(durable), begin.blob_sha256);
}

TEST(Upload, AckOutOfOrderIsAProtocolError) {
  const std::string blob = Blob(500);
  ScriptedServer server([&](ServerSession& s) {
    ASSERT_TRUE(s.Receive().ok());
    ASSERT_TRUE(s.Send(ChunkAck{2, 0}).ok());
    std::string window;
    ReceiveChunksUpTo(s, 200, &window);
    ASSERT_TRUE(s.Send(ChunkAck{2, 200}).ok());  // The second chunk's ACK before the first's.
    DrainUntilTheRobotAborts(s);
  });
  ClientSession client = server.Connect();
  StatusOr<UploadResult> r = SendUpload(client, MakeUploadBegin(2, "r1", 1, {}, blob, 100), blob,
                                        nullptr, UploadOptions{2});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status();
}

}  // namespace
}  // namespace fedec::proto
