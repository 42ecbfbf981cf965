// libFuzzer target behind a valid key: an authenticated session with the server's real
// connection code. Each input runs a server::RobotConnection (the event loop's protocol
// state machine: handshake, decoder, the dispatcher over a Federation and a StateStore
// in a temporary directory), driven by a small blocking loop on one end of a socketpair; the target is the robot on the other end: it completes the real
// handshake with the robot's key, then sends the input's records, each sealed with the
// session key, so that mutations reach the body decoders and the federation's upload,
// join and status handling, not only the tag check.
//
// Input: a list of [u8 type][u8 flags][u32 raw_len][u16 n][n stored bytes] records (the
// frame_decoder target's mode-2 format); flags bit 0 = COMPRESSED.
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "common/base/check.h"
#include "common/base/log.h"
#include "proto_bin/byte_io.h"
#include "proto_bin/frame.h"
#include "proto_bin/session.h"
#include "server/robot_connection.h"
#include "server/federation.h"
#include "tests/reliability/raw_wire.h"

namespace {

using namespace fedec;
using std::chrono::milliseconds;

constexpr char kRobot[] = "r1";

proto::Psk TestPsk() {
  proto::Psk k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(0xa0 + i);
  return k;
}

// The server state every input talks to (kept across inputs, as a daemon's is).
struct World {
  std::unique_ptr<server::StateStore> store;
  std::unique_ptr<server::Federation> federation;
};

World& TheWorld() {
  static World* world = [] {
    base::InitLogging("server_session_fuzz", *base::ParseLogLevel("error"));
    // On tmpfs when there is one: the store fsyncs every chunk, which would dominate.
    static char tmpl[] = "/dev/shm/fedec_session_fuzz.XXXXXX";
    if (::access("/dev/shm", W_OK) != 0) std::memcpy(tmpl, "/tmp/fedec_session_fuzz.XXXXXX", 31);
    CHECK(::mkdtemp(tmpl) != nullptr);
    std::atexit([] { std::filesystem::remove_all(tmpl); });
    auto* w = new World;
    auto store = server::StateStore::Open(tmpl);
    CHECK(store.ok()) << store.status();
    w->store = std::move(*store);
    server::FederationOptions options;
    options.policy = server::RoundPolicy{2, 1, std::chrono::seconds(60)};
    options.fed_ec.eps = 1.0;
    options.fed_ec.embedding_limits.dim = 4;
    options.layout.tensors.push_back({"w", {3}, {0, 0, 0}, true});
    auto federation = server::Federation::Create(w->store.get(), options, base::Clock::Real());
    CHECK(federation.ok()) << federation.status();
    w->federation = std::move(*federation);
    return w;
  }();
  return *world;
}

// Writes the connection's replies, waiting up to 200 ms for room each time.
bool WriteReplies(int fd, server::RobotConnection& c) {
  while (c.has_output()) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 200) <= 0) return false;
    const std::string_view out = c.pending_output();
    const ssize_t n = ::send(fd, out.data(), out.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == EAGAIN) continue;
    if (n <= 0) return false;
    c.Consumed(static_cast<size_t>(n));
  }
  return true;
}

// What the event loop does for one connection, in one thread: read, handle, write,
// until the robot hangs up, the connection closes or it waits for a model.
void Serve(int fd) {
  proto::KeyLookup lookup = [](const std::string& robot) -> StatusOr<proto::Psk> {
    if (robot == kRobot) return TestPsk();
    return NotFoundError("unknown robot");
  };
  server::ProtocolContext context{TheWorld().federation.get(), &lookup, nullptr};
  server::RobotConnection c(1, net::Socket(fd, "fuzz-robot"), std::chrono::nanoseconds(0));
  char buffer[64 * 1024];
  while (c.phase() != server::RobotConnection::Phase::kClosing &&
         c.phase() != server::RobotConnection::Phase::kWaitingModel) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) break;
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0 && errno == EAGAIN) continue;
    if (n <= 0) break;
    c.input().append(buffer, static_cast<size_t>(n));
    c.Handle(context);
    if (!WriteReplies(fd, c)) break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  World& world = TheWorld();
  (void)world;
  int fds[2];
  CHECK_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds), 0);
  std::thread server([fd = fds[0]] { Serve(fd); });
  reliability::RawConnection robot = reliability::RawConnection::Over(net::Socket(fds[1], "server"));
  if (robot.Handshake(kRobot, TestPsk()).ok()) {
    proto::ByteReader r(std::string_view(reinterpret_cast<const char*>(data), size));
    std::string stream;
    while (r.ok() && r.remaining() >= 8) {
      const auto type = static_cast<proto::MessageType>(r.U8());
      const uint16_t flags = static_cast<uint16_t>(r.U8() & proto::kFlagCompressed);
      const uint32_t raw_len = r.U32();
      const size_t n = r.U16();
      std::string_view stored = r.Bytes(std::min(n, r.remaining()));
      stream += robot.SealFrame(type, flags, stored, raw_len);
    }
    (void)robot.Write(stream);
    robot.socket().ShutdownWrite();
    // Replies are drained briefly; a MODEL_REQUEST that waits for a round ends when the
    // robot hangs up (its heartbeat cannot be sent).
    (void)robot.AwaitClose(milliseconds(30));
  }
  robot.socket().Close();
  server.join();
  return 0;
}
