// SendUpload over loopback against a scripted server: resume from the durable offset,
// stop-and-wait chunks, server errors and contradictory ACKs.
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
    StatusOr<ClientSession> c = ClientSession::Connect({"127.0.0.1", listener_.port()}, "r1", Key());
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
  StatusOr<UploadResult> r = SendUpload(client, begin, blob, [&](uint64_t d, uint64_t) {
    progress.push_back(d);
  });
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
    ASSERT_TRUE(s.Send(ChunkAck{2, 400}).ok());  // Claims more than was sent.
    (void)s.Receive();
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

}  // namespace
}  // namespace fedec::proto
