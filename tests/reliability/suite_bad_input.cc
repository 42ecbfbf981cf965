// RELIABILITY.md A: bad input against the live server while honest robots upload.
#include <map>
#include <thread>

#include "common/base/stats.h"
#include "tests/reliability/bad_frames.h"
#include "tests/reliability/connection_flood.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

struct ProbeStats {
  int probes = 0;
  int closed_right = 0;
  std::vector<double> close_ms;
};

// Sends one bad frame on a fresh connection (authenticated first when it needs to be) and
// checks the answer and the close.
void Probe(const LiveServer& server, const BadFrame& bad, Report& report, ProbeStats& stats) {
  ++stats.probes;
  StatusOr<RawConnection> conn = RawConnection::Connect(server.address());
  if (!report.Check(conn.ok(), "A: connect for probe " + bad.name)) return;
  if (bad.needs_auth) {
    Status hs = conn->Handshake(server.robot(1), server.key(1));
    if (!report.Check(hs.ok(), "A: handshake before " + bad.name + ": " + hs.ToString())) return;
  }
  conn->Write(bad.bytes(*conn)).IgnoreError();  // The server may close mid-write.
  CloseObservation seen = conn->AwaitClose(milliseconds(3000));
  const bool right = seen.closed && seen.error && seen.error->code == bad.expected;
  report.Check(right, fmt::format("A: {} -> expected {} and a close; got {} closed={}", bad.name,
                                  proto::ErrorCodeName(bad.expected),
                                  seen.error ? proto::ErrorCodeName(seen.error->code) : "no ERROR",
                                  seen.closed));
  stats.closed_right += right;
  if (seen.closed) stats.close_ms.push_back(seen.close_ms);
}

// A4: a valid handshake and a STATUS_REQUEST delivered one byte at a time.
void ByteAtATime(const LiveServer& server, Report& report) {
  StatusOr<RawConnection> conn = RawConnection::Connect(server.address());
  if (!report.Check(conn.ok(), "A4: connect")) return;
  Status hs = conn->Handshake(server.robot(2), server.key(2), 1, milliseconds(2));
  report.Check(hs.ok(), "A4: a handshake written 1 byte at a time succeeds: " + hs.ToString());
  if (!hs.ok()) return;
  conn->WriteSlowly(conn->Frame(proto::StatusRequest{}), 1, milliseconds(1)).IgnoreError();
  StatusOr<proto::Message> reply = conn->Receive(milliseconds(5000));
  report.Check(reply.ok() && std::holds_alternative<proto::StatusReply>(*reply),
               "A4: a STATUS_REQUEST written 1 byte at a time is answered");
}

// A4: an upload cut mid-chunk is not committed and resumes at the last ACKed chunk.
void TruncatedUpload(const LiveServer& server, Report& report) {
  const std::string blob = ValidBlob(7);
  const uint32_t chunk = 64 * 1024;
  const int robot = 3;
  StatusOr<RawConnection> conn = RawConnection::Connect(server.address());
  if (!report.Check(conn.ok() && conn->Handshake(server.robot(robot), server.key(robot)).ok(),
                    "A4: handshake for the truncated upload")) {
    return;
  }
  proto::UploadBegin begin =
      proto::MakeUploadBegin(1, server.robot(robot), 100, TestEmbedding(robot), blob, chunk);
  conn->Write(conn->Frame(begin)).IgnoreError();
  (void)conn->Receive(milliseconds(5000));
  conn->Write(conn->Frame(proto::UploadChunk{1, 0, blob.substr(0, chunk)})).IgnoreError();
  StatusOr<proto::Message> ack = conn->Receive(milliseconds(5000));
  std::string second = conn->Frame(proto::UploadChunk{1, chunk, blob.substr(chunk, chunk)});
  conn->Write(second.substr(0, second.size() / 2)).IgnoreError();
  conn->socket().Close();
  StatusOr<proto::ClientSession> again = server.Connect(robot);
  if (!report.Check(again.ok(), "A4: reconnect after truncation")) return;
  again->Send(begin).IgnoreError();
  StatusOr<proto::Message> resume = again->Receive();
  const auto* resume_ack = resume.ok() ? std::get_if<proto::ChunkAck>(&*resume) : nullptr;
  report.Check(resume_ack != nullptr && resume_ack->durable_bytes == chunk,
               fmt::format("A4: a resumed upload restarts at the last ACKed chunk ({} bytes); "
                           "got {}", chunk, resume_ack ? resume_ack->durable_bytes : -1));
}

// A5: a bad prefix then a garbage stream; the server must close within 1 s, and a new
// connection must still authenticate.
double GarbageStream(const LiveServer& server, Report& report, uint64_t seed) {
  StatusOr<RawConnection> conn = RawConnection::Connect(server.address());
  if (!report.Check(conn.ok(), "A5: connect")) return 0;
  std::string garbage(1024, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>(seed * 31 + i * 7);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 3000 && conn->Write("XDEC" + garbage).ok(); ++i) {
    std::this_thread::sleep_for(milliseconds(1));  // 1 KiB/ms of garbage, at most 3 s.
  }
  CloseObservation seen = conn->AwaitClose(milliseconds(3000));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  report.Check(seen.closed && ms < 1000, fmt::format("A5: garbage stream closed in {:.0f} ms", ms));
  report.Check(server.Connect(4).ok(), "A5: a new connection authenticates after the garbage");
  return ms;
}

// A3, client side: a server of another version refuses the HELLO; the robot's client
// must fail with FAILED_PRECONDITION (the robot daemon exits on it) and say why.
void ClientHearsVersionRefusal(Report& report) {
  StatusOr<net::Listener> listener = net::Listener::Bind({"127.0.0.1", 0});
  if (!report.Check(listener.ok(), "A3: fake server")) return;
  std::thread fake([&] {
    StatusOr<net::Socket> c = listener->Accept(milliseconds(5000));
    if (!c.ok()) return;
    char buffer[256];
    (void)c->ReadSome(buffer, sizeof(buffer), milliseconds(2000));
    const std::string body = proto::EncodeBody(proto::Error{proto::ErrorCode::kVersionUnsupported,
                                                            "this server speaks versions 2..2"});
    (void)c->WriteAll(PlainFrame(1, static_cast<uint8_t>(proto::MessageType::kError), 0, body,
                                 static_cast<uint32_t>(body.size())),
                      milliseconds(2000));
  });
  StatusOr<proto::ClientSession> session = proto::ClientSession::Connect(
      {"127.0.0.1", listener->port()}, "r1", proto::RandomPsk());
  fake.join();
  const std::string text = session.ok() ? "" : std::string(session.status().message());
  report.Check(session.status().code() == StatusCode::kFailedPrecondition &&
                   text.find("VERSION_UNSUPPORTED") != std::string::npos &&
                   text.find("versions 2..2") != std::string::npos,
               "A3: a version refusal reaches the client as FAILED_PRECONDITION naming it: " +
                   session.status().ToString());
}

// "Server healthy" (RELIABILITY.md): RSS returns to its baseline within 10 s of the
// last bad-input probe. Baseline = RSS before the probes, within max(1 MiB, 5 %): the
// arenas keep a few fragments that only the next round's trim returns.
struct RssReturn {
  double seconds = -1;  // From the last probe to back at baseline; -1: not within 10 s.
  int64_t rss_kib = 0;  // The last sample.
  int64_t tolerance_kib = 0;
  std::string Describe(int64_t baseline_kib) const {
    if (seconds < 0) {
      return fmt::format("RSS NOT back within {} KiB of the {} KiB baseline 10 s after the last "
                         "probe ({} KiB)", tolerance_kib, baseline_kib, rss_kib);
    }
    return fmt::format("RSS back to {} KiB ({:+} KiB from the baseline {} KiB, tolerance {} KiB) "
                       "{:.1f} s after the last probe", rss_kib, rss_kib - baseline_kib,
                       baseline_kib, tolerance_kib, seconds);
  }
};

RssReturn AwaitRssBaseline(const LiveServer& s, int64_t baseline_kib,
                           std::chrono::steady_clock::time_point since) {
  RssReturn out;
  out.tolerance_kib = std::max<int64_t>(1024, baseline_kib / 20);
  const auto limit = since + std::chrono::seconds(10);
  while (true) {
    out.rss_kib = s.RssKib();
    const auto now = std::chrono::steady_clock::now();
    if (out.rss_kib <= baseline_kib + out.tolerance_kib) {
      out.seconds = std::chrono::duration<double>(now - since).count();
      return out;
    }
    if (now >= limit) return out;
    std::this_thread::sleep_for(milliseconds(100));
  }
}

}  // namespace

void RunBadInputSuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 200;
  auto server = LiveServer::Create("bad_input", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "A: start the server")) return;
  LiveServer& s = **server;
  const std::string blob = ValidBlob(1);
  GoodputMeter goodput(s, 10, blob);
  const int uploads = options.Count(5, 15);
  (void)goodput.Measure(1, 0);  // Warm-up, not counted.
  // Long mode: at the robots' 12 Mbit/s, the condition the 10 % criterion is about.
  const double rate = options.long_mode ? 12e6 : 0;
  StatusOr<std::vector<double>> baseline = goodput.Measure(uploads, rate);
  report.Check(baseline.ok(), "A: baseline uploads");
  const int64_t rss0 = s.RssKib();
  const int fds0 = s.FdCount();

  // Every probe P times; RSS sampled after each.
  const int repeats = options.Count(3, 25);
  std::map<std::string, ProbeStats> by_group;
  int64_t rss_max = rss0;
  const std::vector<BadFrame> table = BadFrameTable(options.seed);
  for (const BadFrame& bad : table) {
    for (int i = 0; i < repeats; ++i) {
      Probe(s, bad, report, by_group[bad.group]);
      rss_max = std::max(rss_max, s.RssKib());
    }
  }
  ByteAtATime(s, report);
  ClientHearsVersionRefusal(report);
  TruncatedUpload(s, report);
  const double garbage_ms = GarbageStream(s, report, options.seed);

  // A8 + A10 while honest robots upload: slowloris, silent connections and bad frames.
  const int slow = options.Count(60, 200), silent = options.Count(60, 1000);
  std::atomic<bool> attacking{true};
  std::vector<FloodResult> floods;
  std::thread attacker([&] {
    Report quiet;  // Probe verdicts under load are checked above; here they are load.
    ProbeStats ignored;
    while (attacking.load()) {
      floods.push_back(RunConnectionFlood(s.address(), slow, silent, milliseconds(200),
                                          milliseconds(static_cast<int>(
                                              1000 * setup.handshake_timeout_s + 3000))));
      for (size_t i = 0; i < table.size() && attacking.load(); i += 3) {
        Probe(s, table[i], quiet, ignored);
      }
    }
  });
  std::this_thread::sleep_for(milliseconds(300));  // Let the flood build up first.
  StatusOr<std::vector<double>> attacked = goodput.Measure(uploads, rate);
  const int64_t rss_probes = rss_max;
  report.Check(rss_probes - rss0 < 16 * 1024,
               fmt::format("A: RSS growth over the bad-frame probes {} KiB < 16 MiB", rss_probes - rss0));
  const int64_t rss_flood = s.RssKib();  // One thread per connection: ~20 KiB each.
  attacking = false;
  attacker.join();
  const auto probes_end = std::chrono::steady_clock::now();
  report.Check(attacked.ok(), "A8/A10: honest uploads complete during the flood: " +
                                  (attacked.ok() ? std::string("ok") : attacked.status().ToString()));
  int opened = 0, closed = 0;
  std::vector<double> close_s;
  for (const FloodResult& f : floods) {
    opened += f.opened;
    closed += f.closed;
    close_s.insert(close_s.end(), f.close_s.begin(), f.close_s.end());
  }
  report.Check(opened == closed, fmt::format("A8/A10: the server closed {}/{} unauthenticated "
                                             "connections by the pre-auth deadline", closed, opened));
  int fds = s.FdCount();
  for (int i = 0; i < 100 && fds > fds0 + 2; ++i) {
    std::this_thread::sleep_for(milliseconds(100));
    fds = s.FdCount();
  }
  report.Check(fds <= fds0 + 2, fmt::format("A10: fd count back to baseline {} (now {})", fds0, fds));
  const RssReturn rss_back = AwaitRssBaseline(s, rss0, probes_end);
  if (options.long_mode) {  // Timing-dependent: checked in long mode, reported in both.
    report.Check(rss_back.seconds >= 0,
                 fmt::format("A: RSS back within {} KiB of the {} KiB baseline within 10 s of the "
                             "last probe (now {} KiB)", rss_back.tolerance_kib, rss0, rss_back.rss_kib));
  }
  report.Check(s.running(), "A: the server is alive after every probe");

  std::string groups;
  for (const auto& [group, st] : by_group) {
    groups += fmt::format("{} {}/{} closed right, median {:.1f} ms; ", group, st.closed_right,
                          st.probes, base::Quantile(st.close_ms, 0.5));
  }
  const ProbeStats& bombs = by_group["bomb"];
  report.Figure("Decompression",
                fmt::format("bombs (256 MiB chunk at {}:1, 1 MiB JOIN) declared at <= the cap: "
                            "{}/{} rejected with ERR_BAD_PAYLOAD in median {:.1f} ms, max {:.1f} "
                            "ms; the inflate buffer is raw_len (<= cap), max RSS growth {} KiB",
                            BombRatio(),
                            bombs.closed_right, bombs.probes, base::Quantile(bombs.close_ms, 0.5),
                            base::Quantile(bombs.close_ms, 1.0), rss_probes - rss0));
  const double base_med = baseline.ok() ? base::Quantile(*baseline, 0.5) : 0;
  const double att_med = attacked.ok() ? base::Quantile(*attacked, 0.5) : 0;
  report.Figure("Bad input",
                fmt::format("{} probes each ({}); max RSS growth {} KiB over the probes, {} KiB with the flood "
                            "open; {}; garbage stream closed in "
                            "{:.0f} ms; {} slowloris + {} silent connections x {} floods closed "
                            "after p50/max {:.2f}/{:.2f} s (pre-auth deadline {} s); honest "
                            "{:.0f} KB upload median {:.1f} ms clean vs {:.1f} ms under attack "
                            "(change {:+.0f} %)",
                            repeats, groups, rss_probes - rss0, rss_flood - rss0,
                            rss_back.Describe(rss0), garbage_ms, slow, silent,
                            floods.size(), base::Quantile(close_s, 0.5), base::Quantile(close_s, 1.0),
                            setup.handshake_timeout_s, blob.size() / 1e3, base_med * 1e3,
                            att_med * 1e3, base_med > 0 ? 100 * (att_med / base_med - 1) : 0));
}

}  // namespace fedec::reliability
