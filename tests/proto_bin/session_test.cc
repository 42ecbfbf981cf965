// Sessions over loopback: the handshake (RELIABILITY.md D1, D3, D5), the pre-auth limits
// (A8, A9) and an authenticated exchange. Deadlines are real poll() timeouts of at most a
// few hundred milliseconds.
#include "proto_bin/session.h"

#include <gtest/gtest.h>

#include <thread>

#include "proto_bin/message_codec.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::proto {
namespace {

using std::chrono::milliseconds;

Psk KeyOf(uint8_t seed) {
  Psk k{};
  k.fill(seed);
  return k;
}

// A server that accepts one connection and runs the handshake on a thread.
class OneShotServer {
 public:
  explicit OneShotServer(KeyLookup keys, SessionOptions options = Fast()) {
    StatusOr<net::Listener> l = net::Listener::Bind({"127.0.0.1", 0});
    CHECK_OK(l.status());
    listener_ = std::move(*l);
    thread_ = std::thread([this, keys, options] {
      StatusOr<net::Socket> s = listener_.Accept(milliseconds(2000));
      if (!s.ok()) {
        result_ = s.status();
        return;
      }
      StatusOr<ServerSession> session = ServerSession::Accept(std::move(*s), keys, options);
      if (!session.ok()) {
        result_ = session.status();
        return;
      }
      result_ = OkStatus();
      session_ = std::make_unique<ServerSession>(std::move(*session));
    });
  }
  ~OneShotServer() { Join(); }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  static SessionOptions Fast() {
    SessionOptions o;
    o.handshake_timeout = milliseconds(300);
    o.io_timeout = milliseconds(2000);
    return o;
  }
  base::HostPort address() const { return {"127.0.0.1", listener_.port()}; }
  const Status& result() const { return result_; }
  ServerSession* session() { return session_.get(); }

 private:
  net::Listener listener_;
  std::thread thread_;
  Status result_ = UnknownError("not run");
  std::unique_ptr<ServerSession> session_;
};

KeyLookup Only(const std::string& id, const Psk& key) {
  return [id, key](const std::string& robot) -> StatusOr<Psk> {
    if (robot == id) return key;
    return NotFoundError("unknown robot " + robot);
  };
}

TEST(Session, HandshakeSucceedsAndMessagesFlowBothWays) {
  OneShotServer server(Only("r1", KeyOf(1)));
  StatusOr<ClientSession> client = ClientSession::Connect(server.address(), "r1", KeyOf(1));
  ASSERT_TRUE(client.ok()) << client.status();
  server.Join();
  ASSERT_TRUE(server.result().ok()) << server.result();
  EXPECT_EQ(server.session()->robot_id(), "r1");
  UploadChunk chunk{4, 0, std::string(100000, 'c')};
  ASSERT_TRUE(client->Send(chunk).ok());
  StatusOr<Message> got = server.session()->Receive();
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(std::get<UploadChunk>(*got), chunk);
  ASSERT_TRUE(server.session()->Send(ChunkAck{4, 100000}).ok());
  StatusOr<Message> ack = client->Receive();
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(std::get<ChunkAck>(*ack), (ChunkAck{4, 100000}));
}

TEST(Session, WrongKeyIsRejectedByTheServer) {
  OneShotServer server(Only("r1", KeyOf(1)));
  StatusOr<ClientSession> client = ClientSession::Connect(server.address(), "r1", KeyOf(2));
  EXPECT_EQ(client.status().code(), StatusCode::kUnauthenticated) << client.status();
  server.Join();
  EXPECT_EQ(server.result().code(), StatusCode::kUnauthenticated);
}

TEST(Session, UnknownOrRevokedRobotIsRejectedAtHello) {
  OneShotServer server([](const std::string& id) -> StatusOr<Psk> {
    return PermissionDeniedError("robot " + id + "'s key is revoked");
  });
  StatusOr<ClientSession> client = ClientSession::Connect(server.address(), "r1", KeyOf(1));
  EXPECT_EQ(client.status().code(), StatusCode::kUnauthenticated) << client.status();
  server.Join();
  EXPECT_EQ(server.result().code(), StatusCode::kUnauthenticated);
}

TEST(Session, RobotAsKeyCannotAuthenticateAsRobotB) {
  auto keys = [](const std::string& id) -> StatusOr<Psk> {
    return id == "a" ? KeyOf(0xa) : KeyOf(0xb);
  };
  OneShotServer server(keys);
  StatusOr<ClientSession> client = ClientSession::Connect(server.address(), "b", KeyOf(0xa));
  EXPECT_EQ(client.status().code(), StatusCode::kUnauthenticated);
  server.Join();
  EXPECT_FALSE(server.result().ok());
}

TEST(Session, ClientRejectsAServerThatDoesNotHoldTheKey) {
  // A fake server that answers CHALLENGE and then a made-up AUTH_OK.
  StatusOr<net::Listener> l = net::Listener::Bind({"127.0.0.1", 0});
  ASSERT_TRUE(l.ok());
  std::thread fake([&] {
    StatusOr<net::Socket> s = l->Accept(milliseconds(2000));
    if (!s.ok()) return;
    MessageWriter w;
    char buf[1024];
    (void)s->ReadSome(buf, sizeof(buf), milliseconds(1000));
    (void)s->WriteAll(w.Encode(Challenge{1, RandomNonce()}), milliseconds(1000));
    (void)s->ReadSome(buf, sizeof(buf), milliseconds(1000));
    (void)s->WriteAll(w.Encode(AuthOk{RandomNonce()}), milliseconds(1000));
    (void)s->ReadSome(buf, sizeof(buf), milliseconds(1000));
  });
  StatusOr<ClientSession> client =
      ClientSession::Connect({"127.0.0.1", l->port()}, "r1", KeyOf(1));
  fake.join();
  EXPECT_EQ(client.status().code(), StatusCode::kUnauthenticated);
}

// D3: the captured bytes of a whole valid session, replayed on a new connection, fail at
// AUTH because the server's nonce is fresh.
TEST(Session, ReplayedHandshakeOnANewConnectionIsRejected) {
  HandshakeTranscript old;
  old.robot_id = "r1";
  old.client_nonce = RandomNonce();
  old.server_nonce = RandomNonce();
  MessageWriter w;
  std::string captured = w.Encode(Hello{1, 1, "r1", old.client_nonce}) +
                         w.Encode(Auth{ClientProof(KeyOf(1), old)});
  OneShotServer server(Only("r1", KeyOf(1)));
  StatusOr<net::Socket> s = net::Socket::Connect(server.address(), milliseconds(1000));
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->WriteAll(captured, milliseconds(1000)).ok());
  server.Join();
  EXPECT_EQ(server.result().code(), StatusCode::kUnauthenticated);
}

// A9 + D1: a frame over 1 KiB before authentication is refused at its header; the robot
// gets ERR_TOO_LARGE and the connection closes.
TEST(Session, OversizedPreAuthFrameGetsTooLargeAndAClose) {
  OneShotServer server(Only("r1", KeyOf(1)));
  StatusOr<net::Socket> s = net::Socket::Connect(server.address(), milliseconds(1000));
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->WriteAll(testing::Header(MessageType::kHello, 0, 5000, 5000), milliseconds(1000)).ok());
  server.Join();
  EXPECT_EQ(server.result().code(), StatusCode::kResourceExhausted) << server.result();
  MessageReader reader;
  std::string reply;
  char buf[1024];
  while (true) {
    StatusOr<size_t> n = s->ReadSome(buf, sizeof(buf), milliseconds(1000));
    if (!n.ok() || *n == 0) break;
    reply.append(buf, *n);
  }
  std::vector<Message> got = testing::FeedAll(reader, reply);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<Error>(got[0]).code, ErrorCode::kTooLarge);
}

// A8: a connection that never finishes the handshake is closed at the pre-auth deadline.
TEST(Session, SilentConnectionIsClosedAtThePreAuthDeadline) {
  OneShotServer server(Only("r1", KeyOf(1)));
  StatusOr<net::Socket> s = net::Socket::Connect(server.address(), milliseconds(1000));
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->WriteAll("FDE", milliseconds(1000)).ok());  // A slowloris start.
  const auto start = std::chrono::steady_clock::now();
  server.Join();
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(server.result().code(), StatusCode::kDeadlineExceeded) << server.result();
  EXPECT_LT(waited, milliseconds(1500));
}

TEST(Session, ThrottledClientSendsAtItsRateOnTheFakeClock) {
  OneShotServer server(Only("r1", KeyOf(1)));
  base::FakeClock clock;
  SessionOptions o;
  o.send_rate_bits_per_s = 12e6;
  o.clock = &clock;
  StatusOr<ClientSession> client = ClientSession::Connect(server.address(), "r1", KeyOf(1), o);
  ASSERT_TRUE(client.ok()) << client.status();
  server.Join();
  ASSERT_TRUE(server.result().ok());
  std::string random(1 << 20, '\0');
  for (size_t i = 0; i < random.size(); ++i) random[i] = static_cast<char>((i * 2654435761u) >> 13);
  std::thread drain([&] { (void)server.session()->Receive(); });
  ASSERT_TRUE(client->Send(UploadChunk{1, 0, random}).ok());
  drain.join();
  const double slept_s = std::chrono::duration<double>(clock.total_slept()).count();
  // The handshake frames spent part of the initial burst; the rest is paced at 1.5 MB/s.
  const double expected = (double(client->bytes_sent()) - 64 * 1024) / 1.5e6;
  EXPECT_NEAR(slept_s, expected, 0.01);
}

}  // namespace
}  // namespace fedec::proto
