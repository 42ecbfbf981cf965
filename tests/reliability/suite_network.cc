// RELIABILITY.md F: resets at chosen bytes (F4) and a silent partition (F5) through the
// FaultProxy, and the throttle's accuracy over the whole transfer and per 10 s window
// (F1) through the live server.
#include <random>
#include <thread>

#include "common/base/stats.h"
#include "common/net/token_bucket.h"
#include "proto_bin/upload.h"
#include "tests/reliability/fault_proxy.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

constexpr uint32_t kChunk = 64 * 1024;
// Robot->server bytes that are not blob bytes: HELLO (16 + 38) and AUTH (16 + 32) frames,
// then per frame 16 header + 16 tag bytes, and 20 bytes of UPLOAD_CHUNK fields.
constexpr int64_t kHandshakeUpBytes = 102;
constexpr int64_t kChunkOverheadBytes = 52;

// F4: K uploads, each reset by the proxy at a byte spread over the whole upload, then
// resumed directly; the re-sent bytes are what the reset attempt sent past the resume
// point.
void Resets(const RunOptions& options, Report& report) {
  const int trials = options.Count(50, 200);
  ServerSetup setup;
  setup.robots = trials + 1;
  auto server = LiveServer::Create("resets", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "F4: start")) return;
  LiveServer& s = **server;
  auto proxy = FaultProxy::Start(s.address());
  if (!report.Check(proxy.ok(), "F4: proxy")) return;
  const std::string blob = ValidBlob(61);
  const int64_t chunks = static_cast<int64_t>((blob.size() + kChunk - 1) / kChunk);
  const int64_t wire_total = kHandshakeUpBytes + 200 + static_cast<int64_t>(blob.size()) +
                             chunks * kChunkOverheadBytes;
  std::mt19937_64 rng(options.seed);
  int committed = 0;
  std::vector<double> resent, resume_s;
  for (int t = 0; t < trials; ++t) {
    const int robot = t + 1;
    const int64_t reset_at = wire_total * (2 * t + 1) / (2 * trials) +
                             static_cast<int64_t>(rng() % 64) - 32;
    (*proxy)->Queue({std::max<int64_t>(1, reset_at), -1, -1});
    UploadOutcome cut = UploadVia(s, (*proxy)->address(), robot, 1, blob, kChunk, {});
    const int64_t sent_up = (*proxy)->last_up_bytes();
    UploadOutcome resumed = UploadAs(s, robot, 1, blob, kChunk);
    committed += resumed.status.ok() || cut.status.ok();
    if (!resumed.status.ok()) continue;
    resume_s.push_back(resumed.seconds);
    // Blob bytes the cut attempt got onto the wire, minus what the server had kept.
    const int64_t frames = std::max<int64_t>(0, sent_up - kHandshakeUpBytes - 200) /
                           (kChunk + kChunkOverheadBytes) + 1;
    const int64_t blob_sent = std::max<int64_t>(
        0, sent_up - kHandshakeUpBytes - 200 - frames * kChunkOverheadBytes);
    resent.push_back(static_cast<double>(std::max<int64_t>(
        0, blob_sent - static_cast<int64_t>(resumed.result.resumed_from_bytes))));
  }
  report.Check(committed == trials, fmt::format("F4: {}/{} reset uploads committed", committed, trials));
  const double worst = base::Quantile(resent, 1.0);
  // The robot keeps a window of chunks in flight: a reset costs at most that window.
  const double window_bytes = double(proto::kDefaultWindowChunks) * kChunk;
  report.Check(worst <= window_bytes + 512,
               fmt::format("F4: at most the window ({} chunks) re-sent per reset (worst {:.0f} B)",
                           proto::kDefaultWindowChunks, worst));
  report.Figure("Transfer",
                fmt::format("{} resets at bytes spread over a {} KB upload (64 KiB chunks): {}/{} "
                            "committed; re-sent per reset mean/max {:.0f}/{:.0f} B (<= the window); "
                            "resume (reconnect + rest of the upload, unthrottled loopback) p50 "
                            "{:.3f} s",
                            trials, blob.size() / 1000, committed, trials, base::Mean(resent), worst,
                            base::Quantile(resume_s, 0.5)));
}

// F5: the proxy stops relaying mid-upload without closing; the robot's read deadline
// (io_timeout 1 s here) must notice, and the robot then finishes directly.
void SilentPartition(Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  setup.io_timeout_s = 2;
  auto server = LiveServer::Create("partition", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "F5: start")) return;
  LiveServer& s = **server;
  auto proxy = FaultProxy::Start(s.address());
  if (!report.Check(proxy.ok(), "F5: proxy")) return;
  const std::string blob = ValidBlob(71);
  (*proxy)->Queue({-1, 300000, -1});
  proto::SessionOptions options;
  options.io_timeout = milliseconds(1000);
  const auto t0 = SteadyClock::now();
  UploadOutcome cut = UploadVia(s, (*proxy)->address(), 1, 1, blob, kChunk, options);
  const double detect_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  report.Check(cut.status.code() == StatusCode::kDeadlineExceeded,
               "F5: the partition ends the upload with DEADLINE_EXCEEDED: " + cut.status.ToString());
  UploadOutcome after = UploadAs(s, 1, 1, blob, kChunk);
  report.Check(after.status.ok(), "F5: the robot finishes after the partition");
  report.Figure("Partition", fmt::format("silent partition after 300 KB (proxy holds, never "
                                         "closes): detected by the 1 s read deadline, upload "
                                         "attempt ended after {:.2f} s; resumed at {} B and "
                                         "committed", detect_s, after.result.resumed_from_bytes));
}

// F1: an upload at 12 Mbit/s through the session's token bucket. The throttle's rate is
// the wire bytes it paced (every chunk frame) over the time from the server's reply to
// UPLOAD_BEGIN to the last chunk handed to the socket; the end-to-end time adds what is
// not the throttle's: the client's SHA-256 of the whole blob before UPLOAD_BEGIN and the
// server's verification and commit after the last byte (reported apart: they were what
// made an earlier whole-transfer figure read -3.7 %). Windows of 10 s use ACK times.
void Throttle(const RunOptions& options, Report& report) {
  const size_t bytes = options.long_mode ? 100u << 20 : 3u << 20;
  ServerSetup setup;
  setup.robots = 2;
  auto server = LiveServer::Create("throttle", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "F1: start")) return;
  LiveServer& s = **server;
  std::string blob(bytes, '\0');
  std::mt19937_64 rng(options.seed);
  for (char& c : blob) c = static_cast<char>(rng());
  const double rate = 12e6;
  proto::SessionOptions session_options;
  session_options.send_rate_bits_per_s = rate;
  StatusOr<proto::ClientSession> session = s.Connect(1, session_options);
  if (!report.Check(session.ok(), "F1: connect")) return;
  std::vector<std::pair<double, uint64_t>> acks;
  auto since = [](SteadyClock::time_point t) {
    return std::chrono::duration<double>(SteadyClock::now() - t).count();
  };
  const auto t0 = SteadyClock::now();
  proto::UploadBegin begin = proto::MakeUploadBegin(1, s.robot(1), 100, TestEmbedding(1), blob, 1 << 20);
  const double hash_s = since(t0);
  const auto t_send = SteadyClock::now();
  const uint64_t wire_before = session->bytes_sent();
  proto::UploadResult partial;
  // Random bytes are not a model: the server refuses the commit, after every chunk was ACKed.
  (void)proto::SendUpload(*session, begin, blob, [&](uint64_t durable, uint64_t) {
    acks.push_back({since(t_send), durable});
  }, {.partial = &partial});
  const double t_end = since(t_send);
  if (!report.Check(acks.size() >= 2, "F1: ACKs received")) return;
  const double begin_s = acks.front().first;       // UPLOAD_BEGIN and its ACK.
  const double paced_end = std::chrono::duration<double>(partial.sending).count();
  const double paced_s = paced_end - begin_s;
  // Chunk frames only: UPLOAD_BEGIN went out before the clock of the pacing started.
  const double paced_bytes =
      double(session->bytes_sent() - wire_before);
  const double paced_rate = (paced_bytes - 200) * 8 / paced_s;  // ~200 B of UPLOAD_BEGIN.
  // The bucket starts full: its 64 KiB go at once, the rest at the rate.
  const double steady_rate =
      (paced_bytes - 200 - double(net::kDefaultBurstBytes)) * 8 / paced_s;
  const double goodput = double(blob.size()) * 8 / (hash_s + t_end);
  double worst_window = 0;
  int windows = 0;
  for (double w = 10; w + 10 <= paced_end; w += 10) {
    auto at = [&](double t) {
      uint64_t b = 0;
      for (const auto& [ta, ba] : acks) if (ta <= t) b = ba;
      return b;
    };
    const double window_rate = (at(w + 10) - at(w)) * 8.0 / 10;
    worst_window = std::max(worst_window, std::abs(window_rate / rate - 1));
    ++windows;
  }
  // Only the bucket's bound is asserted: a loaded machine can make the pacing slower (the
  // accuracy is the figure), never faster than the bucket allows (64 KiB of burst).
  report.Check(paced_rate < 1.03 * rate,
               fmt::format("F1: the bucket's rate {:.3f} Mbit/s does not exceed 12 by 3 %",
                           paced_rate / 1e6));
  report.Figure("Throttle",
                fmt::format("{:.0f} MiB at 12 Mbit/s to the live server through the session's "
                            "bucket (1 MiB chunks): paced {:.3f} Mbit/s ({:+.2f} %) over {:.2f} s, {:+.2f} % "
                            "without the initial 64 KiB burst; "
                            "{}; end to end {:.2f} s = {:.3f} Mbit/s ({:+.2f} %): client SHA-256 "
                            "{:.2f} s + UPLOAD_BEGIN {:.2f} s + pacing + server verify and "
                            "commit {:.2f} s",
                            bytes / 1048576.0, paced_rate / 1e6, 100 * (paced_rate / rate - 1),
                            paced_s, 100 * (steady_rate / rate - 1),
                            windows > 0 ? fmt::format("worst of {} 10 s windows {:.1f} %", windows,
                                                      100 * worst_window)
                                        : std::string("no full 10 s window in the fast mode"),
                            hash_s + t_end, goodput / 1e6, 100 * (goodput / rate - 1), hash_s,
                            begin_s, t_end - paced_end));
}

}  // namespace

void RunNetworkSuite(const RunOptions& options, Report& report) {
  Resets(options, report);
  SilentPartition(report);
  Throttle(options, report);
}

}  // namespace fedec::reliability
