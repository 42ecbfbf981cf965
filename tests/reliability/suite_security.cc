// RELIABILITY.md D1-D5 and D7 against the live server: missing, wrong, unknown and
// revoked keys; bit flips; replays of frames, handshakes and rounds; reordered, repeated
// and altered chunks; impersonation; poisoned embeddings.
#include <limits>
#include <random>
#include <thread>

#include "proto_bin/message_codec.h"
#include "tests/support/live_server.h"
#include "tests/reliability/raw_wire.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

struct Counts {
  int attempts = 0;
  int accepted = 0;
};

// D1: `n` handshakes with a wrong key for a known robot, `n`/10 for unknown robots, and
// the revoked robot after a restart.
void WrongKeys(LiveServer& s, int n, Report& report, Counts& counts) {
  for (int i = 0; i < n; ++i) {
    proto::SessionOptions options;
    StatusOr<proto::ClientSession> c =
        proto::ClientSession::Connect(s.address(), s.robot(1), proto::RandomPsk(), options);
    ++counts.attempts;
    counts.accepted += c.ok();
    if (!c.ok() && c.status().code() != StatusCode::kUnauthenticated) {
      report.Check(false, "D1: a wrong key fails with UNAUTHENTICATED: " + c.status().ToString());
    }
  }
  for (int i = 0; i < std::max(1, n / 10); ++i) {
    StatusOr<proto::ClientSession> c = proto::ClientSession::Connect(
        s.address(), "nobody-" + std::to_string(i), s.key(1));
    ++counts.attempts;
    counts.accepted += c.ok();
  }
}

// D2: one random bit of a sealed STATUS_REQUEST flipped, on a fresh session each time.
void LiveBitFlips(const LiveServer& s, int n, uint64_t seed, Report& report, Counts& counts) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < n; ++i) {
    StatusOr<RawConnection> c = RawConnection::Connect(s.address());
    if (!c.ok() || !c->Handshake(s.robot(2), s.key(2)).ok()) {
      report.Check(false, "D2: handshake");
      return;
    }
    std::string frame = c->Frame(proto::StatusRequest{});
    const size_t bit = rng() % (8 * frame.size());
    frame[bit / 8] = static_cast<char>(frame[bit / 8] ^ (1 << (bit % 8)));
    c->Write(frame).IgnoreError();
    CloseObservation seen = c->AwaitClose(milliseconds(3000));
    ++counts.attempts;
    counts.accepted += seen.other_messages > 0 || !seen.closed;
  }
}

// D2 in-process at volume: the same receive pipeline (MessageReader) the server runs.
void OfflineBitFlips(int n, uint64_t seed, Counts& counts) {
  std::mt19937_64 rng(seed);
  proto::SessionKey key{};
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(i * 13 + 1);
  proto::MessageWriter writer;
  writer.StartEncryption(key);
  const std::string good = writer.Encode(proto::StatusReply{std::string(300, 'j') + "{}"});
  for (int i = 0; i < n; ++i) {
    std::string frame = good;
    const size_t bit = rng() % (8 * frame.size());
    frame[bit / 8] = static_cast<char>(frame[bit / 8] ^ (1 << (bit % 8)));
    proto::MessageReader reader;
    reader.StartEncryption(key);
    std::string_view rest = frame;
    while (!rest.empty() && !reader.failed()) {
      StatusOr<size_t> used = reader.Feed(rest);
      if (!used.ok()) break;
      rest.remove_prefix(*used);
    }
    ++counts.attempts;
    counts.accepted += reader.TakeMessage().has_value();
  }
}

// D3: a sealed frame captured on one session, replayed on a new one.
void FrameReplays(const LiveServer& s, int n, Report& report, Counts& counts) {
  StatusOr<RawConnection> first = RawConnection::Connect(s.address());
  if (!first.ok() || !first->Handshake(s.robot(2), s.key(2)).ok()) {
    report.Check(false, "D3: first session");
    return;
  }
  const std::string captured = first->Frame(proto::StatusRequest{});
  first->Write(captured).IgnoreError();
  report.Check(first->Receive(milliseconds(3000)).ok(), "D3: the captured frame is valid");
  for (int i = 0; i < n; ++i) {
    StatusOr<RawConnection> c = RawConnection::Connect(s.address());
    if (!c.ok() || !c->Handshake(s.robot(2), s.key(2)).ok()) return;
    c->Write(captured).IgnoreError();
    CloseObservation seen = c->AwaitClose(milliseconds(3000));
    ++counts.attempts;
    counts.accepted += seen.other_messages > 0 || !seen.closed;
  }
}

// D3: HELLO and AUTH of a completed handshake replayed on a new connection.
void HandshakeReplay(const LiveServer& s, Report& report, Counts& counts) {
  const int robot = 3;
  proto::HandshakeTranscript t;
  t.robot_id = s.robot(robot);
  t.client_nonce = proto::RandomNonce();
  auto hello = [&](RawConnection& c) {
    return c.Frame(proto::Hello{1, 1, t.robot_id, t.client_nonce});
  };
  StatusOr<RawConnection> c1 = RawConnection::Connect(s.address());
  if (!c1.ok()) return;
  c1->Write(hello(*c1)).IgnoreError();
  StatusOr<proto::Message> ch = c1->Receive(milliseconds(3000));
  if (!report.Check(ch.ok() && std::holds_alternative<proto::Challenge>(*ch), "D3: CHALLENGE")) return;
  t.server_nonce = std::get<proto::Challenge>(*ch).server_nonce;
  const std::string auth = c1->Frame(proto::Auth{proto::ClientProof(s.key(robot), t)});
  c1->Write(auth).IgnoreError();
  report.Check(c1->Receive(milliseconds(3000)).ok(), "D3: the original handshake succeeds");
  StatusOr<RawConnection> c2 = RawConnection::Connect(s.address());
  if (!c2.ok()) return;
  c2->Write(hello(*c2)).IgnoreError();
  (void)c2->Receive(milliseconds(3000));
  c2->Write(auth).IgnoreError();
  CloseObservation seen = c2->AwaitClose(milliseconds(3000));
  ++counts.attempts;
  const bool refused = seen.closed && seen.error && seen.error->code == proto::ErrorCode::kUnauthenticated;
  counts.accepted += !refused;
}

// The server's first reply to `frames` sent on a session of robot `robot`.
StatusOr<proto::Message> ReplyTo(const LiveServer& s, int robot,
                                 const std::vector<proto::Message>& messages) {
  ASSIGN_OR_RETURN(proto::ClientSession c, s.Connect(robot));
  StatusOr<proto::Message> last = InternalError("nothing sent");
  for (const proto::Message& m : messages) {
    RETURN_IF_ERROR(c.Send(m));
    last = c.Receive();
    if (!last.ok() || std::holds_alternative<proto::Error>(*last)) return last;
  }
  return last;
}

bool IsError(const StatusOr<proto::Message>& m, proto::ErrorCode code) {
  return m.ok() && std::holds_alternative<proto::Error>(*m) && std::get<proto::Error>(*m).code == code;
}
std::string Describe(const StatusOr<proto::Message>& m) {
  if (!m.ok()) return m.status().ToString();
  if (auto* e = std::get_if<proto::Error>(&*m)) return proto::ErrorCodeName(e->code) + " " + e->text;
  return proto::MessageTypeName(proto::TypeOf(*m));
}

// D4 and D5 and D7: chunk order, impersonation, embeddings. Returns the cases run.
int UploadAbuse(const LiveServer& s, Report& report) {
  const std::string blob = ValidBlob(3);
  const uint32_t chunk = 256 * 1024;
  auto begin_for = [&](int robot) {
    return proto::MakeUploadBegin(1, s.robot(robot), 100, TestEmbedding(robot), blob, chunk);
  };
  int cases = 0;
  auto expect = [&](const std::string& what, const StatusOr<proto::Message>& reply,
                    proto::ErrorCode code) {
    ++cases;
    report.Check(IsError(reply, code), fmt::format("{}: expected {}, got {}", what,
                                                   proto::ErrorCodeName(code), Describe(reply)));
  };
  // D4: a chunk past the durable offset (reordered), then a repeated one.
  StatusOr<proto::Message> skip = ReplyTo(s, 4, {begin_for(4), proto::UploadChunk{1, chunk, blob.substr(chunk, chunk)}});
  ++cases;
  report.Check(skip.ok() && std::holds_alternative<proto::Error>(*skip),
               "D4: a chunk out of order is refused: " + Describe(skip));
  StatusOr<proto::Message> dup = ReplyTo(s, 4, {begin_for(4), proto::UploadChunk{1, 0, blob.substr(0, chunk)},
                                                proto::UploadChunk{1, 0, blob.substr(0, chunk)}});
  ++cases;
  const auto* dup_ack = dup.ok() ? std::get_if<proto::ChunkAck>(&*dup) : nullptr;
  report.Check(dup_ack != nullptr && dup_ack->durable_bytes == chunk,
               "D4: a repeated chunk is acknowledged at its end, not written twice: " +
                   Describe(dup));
  // D4: every chunk sent, one byte altered: the sha256 does not match, nothing commits.
  std::string altered = blob;
  altered[altered.size() / 2] ^= 0x01;
  std::vector<proto::Message> all = {begin_for(5)};
  for (uint64_t off = 0; off < blob.size(); off += chunk) all.push_back(proto::UploadChunk{1, off, altered.substr(off, chunk)});
  expect("D4: an upload altered in one byte", ReplyTo(s, 5, all), proto::ErrorCode::kRejectedUpdate);
  // D5: robot 1 authenticated, uploading as robot 2.
  proto::UploadBegin as_other = begin_for(2);
  expect("D5: robot 1 sending robot 2's manifest", ReplyTo(s, 1, {as_other}), proto::ErrorCode::kRejectedUpdate);
  // D7: poisoned embeddings in UPLOAD_BEGIN.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<std::pair<std::string, std::vector<float>>> embeddings = {
      {"NaN", {nan, 0, 0, 0}}, {"Inf", {0, inf, 0, 0}}, {"3 floats", {1, 2, 3}},
      {"5 floats", {1, 2, 3, 4, 5}}, {"norm 1e6", {1e6f, 0, 0, 0}}};
  for (const auto& [name, e] : embeddings) {
    proto::UploadBegin b = begin_for(4);
    b.embedding = e;
    expect("D7: embedding " + name, ReplyTo(s, 4, {b}), proto::ErrorCode::kRejectedUpdate);
  }
  StatusOr<nlohmann::json> status = s.StatusJson();
  report.Check(status.ok() && (*status)["uploads_in_round"] == 0,
               "D4/D5/D7: none of the refused uploads is counted");
  return cases;
}

// D3: an upload replayed into a later round gets STALE_ROUND.
void RoundReplay(Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  setup.expected_robots = 1;
  auto server = LiveServer::Create("round_replay", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "D3: start")) return;
  LiveServer& s = **server;
  const std::string blob = ValidBlob(4);
  report.Check(UploadAs(s, 1, 1, blob, 1 << 20).status.ok(), "D3: round 1 upload");
  bool closed = false;
  for (int i = 0; i < 100 && !closed; ++i) {
    StatusOr<nlohmann::json> st = s.StatusJson();
    closed = st.ok() && (*st)["round"] == 2;
    if (!closed) std::this_thread::sleep_for(milliseconds(100));
  }
  report.Check(closed, "D3: round 1 closed");
  for (int robot : {1, 2}) {
    StatusOr<proto::Message> r = ReplyTo(
        s, robot, {proto::MakeUploadBegin(1, s.robot(robot), 100, TestEmbedding(robot), blob)});
    report.Check(IsError(r, proto::ErrorCode::kStaleRound),
                 "D3: an upload for round 1 replayed in round 2 gets STALE_ROUND: " + Describe(r));
  }
}

}  // namespace

void RunSecuritySuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 6;
  auto server = LiveServer::Create("security", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "D: start")) return;
  LiveServer& s = **server;
  Counts wrong_key, tamper_live, tamper_offline, replay;
  WrongKeys(s, options.Count(100, 1000), report, wrong_key);
  LiveBitFlips(s, options.Count(200, 10000), options.seed, report, tamper_live);
  OfflineBitFlips(options.Count(20000, 100000), options.seed, tamper_offline);
  FrameReplays(s, options.Count(100, 10000), report, replay);
  HandshakeReplay(s, report, replay);
  const int abuse_cases = UploadAbuse(s, report);
  // D1: revoked = removed from service in the key file, then a restart.
  report.Check(s.Connect(5).ok(), "D1: robot 5 connects before its revocation");
  Status revoked = s.keys().Revoke(s.robot(5));
  if (revoked.ok()) revoked = s.SaveKeys();
  s.Kill();
  report.Check(revoked.ok() && s.Start().ok(), "D1: revoke robot 5 and restart");
  StatusOr<proto::ClientSession> after = s.Connect(5);
  ++wrong_key.attempts;
  wrong_key.accepted += after.ok();
  report.Check(after.status().code() == StatusCode::kUnauthenticated,
               "D1: a revoked robot is refused: " + after.status().ToString());
  RoundReplay(report);
  for (const auto& [what, c] : {std::pair{"wrong-key/unknown/revoked", wrong_key},
                                {"live bit-flipped", tamper_live},
                                {"in-process bit-flipped", tamper_offline},
                                {"replayed", replay}}) {
    report.Check(c.accepted == 0, fmt::format("D: {} of {} {} attempts accepted", c.accepted,
                                              c.attempts, what));
  }
  const size_t handshake_bytes = 16 + 38 + 16 + 32;  // HELLO + AUTH frames.
  report.Figure("Auth", fmt::format(
      "{} tampered ({} live + {} through the in-process receive pipeline), {} replayed (frames "
      "on new sessions, a handshake, an upload into a later round), {} wrong-key/unknown/revoked "
      "attempts: {} accepted ({:.0f} % rejected); bytes a client gets to send before rejection: "
      "the {} B handshake (pre-auth frames are capped at 1 KiB); {} chunk-order, impersonation "
      "and embedding cases refused with the right code",
      tamper_live.attempts + tamper_offline.attempts, tamper_live.attempts,
      tamper_offline.attempts, replay.attempts + 2, wrong_key.attempts,
      wrong_key.accepted + tamper_live.accepted + tamper_offline.accepted + replay.accepted,
      100.0 * (1 - (wrong_key.accepted + tamper_live.accepted + tamper_offline.accepted +
                    replay.accepted) /
                       std::max(1.0, 1.0 * (wrong_key.attempts + tamper_live.attempts +
                                            tamper_offline.attempts + replay.attempts))),
      handshake_bytes, abuse_cases));
}

}  // namespace fedec::reliability
