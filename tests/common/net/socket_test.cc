// Sockets on loopback only. Deadlines here are real poll() timeouts of tens of
// milliseconds (the kernel, not a sleep, does the waiting).
#include "common/net/socket.h"

#include <gtest/gtest.h>

#include <sys/socket.h>

#include <thread>

namespace fedec::net {
namespace {

using std::chrono::milliseconds;

struct Pair {
  Listener listener;
  Socket client, server;
};

Pair Connected() {
  Pair p;
  StatusOr<Listener> l = Listener::Bind({"127.0.0.1", 0});
  CHECK_OK(l.status());
  p.listener = std::move(*l);
  StatusOr<Socket> c = Socket::Connect({"127.0.0.1", p.listener.port()}, milliseconds(1000));
  CHECK_OK(c.status());
  p.client = std::move(*c);
  StatusOr<Socket> s = p.listener.Accept(milliseconds(1000));
  CHECK_OK(s.status());
  p.server = std::move(*s);
  return p;
}

TEST(Socket, WritesAndReadsOverLoopback) {
  Pair p = Connected();
  ASSERT_TRUE(p.client.WriteAll("hello", milliseconds(1000)).ok());
  char buf[16];
  StatusOr<size_t> n = p.server.ReadSome(buf, sizeof(buf), milliseconds(1000));
  ASSERT_TRUE(n.ok()) << n.status();
  EXPECT_EQ(std::string(buf, *n), "hello");
}

TEST(Socket, ReadFromASilentPeerMissesItsDeadline) {
  Pair p = Connected();
  char buf[16];
  StatusOr<size_t> n = p.server.ReadSome(buf, sizeof(buf), milliseconds(30));
  EXPECT_EQ(n.status().code(), StatusCode::kDeadlineExceeded);
}

TEST(Socket, ReadAfterPeerClosesReturnsEndOfStream) {
  Pair p = Connected();
  p.client.Close();
  char buf[16];
  StatusOr<size_t> n = p.server.ReadSome(buf, sizeof(buf), milliseconds(1000));
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0u);
}

TEST(Socket, ConnectToAClosedPortFails) {
  uint16_t port;
  {
    StatusOr<Listener> l = Listener::Bind({"127.0.0.1", 0});
    ASSERT_TRUE(l.ok());
    port = l->port();
  }
  EXPECT_FALSE(Socket::Connect({"127.0.0.1", port}, milliseconds(1000)).ok());
}

TEST(Socket, AcceptWithNoClientMissesItsDeadline) {
  StatusOr<Listener> l = Listener::Bind({"127.0.0.1", 0});
  ASSERT_TRUE(l.ok());
  EXPECT_EQ(l->Accept(milliseconds(20)).status().code(), StatusCode::kDeadlineExceeded);
}

TEST(Socket, WriteToAPeerThatNeverReadsMissesItsDeadline) {
  Pair p = Connected();
  std::string big(64 << 20, 'x');  // Far more than both socket buffers hold.
  Status s = p.client.WriteAll(big, milliseconds(50));
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
}

TEST(Socket, ThrottledWriteSleepsOnTheBucketsClock) {
  Pair p = Connected();
  base::FakeClock clock;
  TokenBucket bucket(8e6, 16 * 1024, &clock);  // 1 MB/s on a fake clock.
  std::string data(200 * 1024, 'y');
  std::thread reader([&] {
    char buf[65536];
    size_t got = 0;
    while (got < data.size()) {
      StatusOr<size_t> n = p.server.ReadSome(buf, sizeof(buf), milliseconds(2000));
      if (!n.ok() || *n == 0) break;
      got += *n;
    }
  });
  ASSERT_TRUE(p.client.WriteAll(data, milliseconds(2000), &bucket).ok());
  reader.join();
  const double slept_s = std::chrono::duration<double>(clock.total_slept()).count();
  EXPECT_NEAR(slept_s, (200.0 - 16.0) * 1024 / 1e6, 1e-3);
}

TEST(Socket, KeepaliveIsEnabled) {
  Pair p = Connected();
  int on = 0;
  socklen_t len = sizeof(on);
  ASSERT_EQ(getsockopt(p.client.fd(), SOL_SOCKET, SO_KEEPALIVE, &on, &len), 0);
  EXPECT_EQ(on, 1);
}

}  // namespace
}  // namespace fedec::net
