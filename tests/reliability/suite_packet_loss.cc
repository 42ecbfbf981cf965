// RELIABILITY.md F3, packet loss: uploads at 12 Mbit/s from inside a network namespace
// whose veth link drops 0 %, 1 % and 5 % of the packets in each direction (nftables
// `numgen random`, testing::VethNamespace: this kernel has no netem) to the live server on
// the host end, paced two ways: by the session's token bucket over the unshaped veth
// (what a robot does), and by a kernel tbf of 12 mbit on the namespace's egress with no
// app bucket (a real bottleneck, where TCP's loss recovery costs link time). Every upload
// must commit (the server verifies the blob's SHA-256 at the commit); in the long mode
// the median must also be within 1.5x the time 12 Mbit/s needs (the uploads over it are
// counted); goodput is the figure. Skipped, with the reason, where namespaces or nft are
// unavailable (not root, no CAP_SYS_ADMIN, no nft).
#include <algorithm>
#include <optional>
#include <thread>

#include "common/base/stats.h"
#include "tests/support/veth_namespace.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

constexpr double kRateBitsPerS = 12e6;
constexpr uint32_t kChunk = 64 * 1024;

struct LossRun {
  int committed = 0;
  int intact = 0;
  std::vector<double> seconds;
  std::string drops;
  int retries = 0;           // Attempts after a failed one (a robot reconnects and resumes).
  std::string first_error;  // Of the first attempt that failed, if one did.
};

// A robot whose connection fails (at 5 % loss a lost SYN or handshake segment costs TCP a
// 1 s RTO, twice in a row more than the 2 s handshake deadline) reconnects and resumes at
// the last ACK; the suite does the same, up to this many attempts per upload.
constexpr int kAttemptsPerUpload = 3;

// Uploads `uploads` times as robots first_robot, ... from a thread inside `ns`.
LossRun UploadThroughLoss(const LiveServer& s, const testing::VethNamespace& ns, int first_robot,
                          int uploads, const std::string& blob, double app_rate_bits_per_s) {
  LossRun run;
  std::vector<int> committed_robots;
  std::thread client([&] {
    if (!testing::EnterNetworkNamespace(ns.fd())) return;
    proto::SessionOptions options;
    options.send_rate_bits_per_s = app_rate_bits_per_s;
    options.io_timeout = std::chrono::seconds(10);
    for (int i = 0; i < uploads; ++i) {
      UploadOutcome o;
      double seconds = 0;
      for (int attempt = 0; attempt < kAttemptsPerUpload; ++attempt) {
        if (attempt > 0) ++run.retries;
        o = UploadVia(s, s.address(), first_robot + i, 1, blob, kChunk, options);
        seconds += o.seconds;
        if (o.status.ok()) break;
        if (run.first_error.empty()) run.first_error = o.status.ToString();
      }
      if (!o.status.ok()) continue;
      ++run.committed;
      run.seconds.push_back(seconds);
      committed_robots.push_back(first_robot + i);
    }
  });
  client.join();
  // The server has the whole blob committed: UPLOAD_BEGIN again resumes at its end. Asked
  // from the host's namespace, where the server's veth address is local, so the answer is
  // about the stored upload and not one more trip through the lossy link.
  for (const int robot : committed_robots) {
    StatusOr<uint64_t> at = ResumeOffset(s, robot, 1, blob, kChunk);
    run.intact += at.ok() && *at == blob.size();
    if (!at.ok() && run.first_error.empty()) run.first_error = at.status().ToString();
  }
  run.drops = ns.DropCounters();
  return run;
}

struct Level {
  double loss_percent;
  bool kernel_tbf;  // Paced by a tbf on the namespace's egress instead of the app bucket.
  const char* pacing() const { return kernel_tbf ? "kernel tbf" : "app bucket"; }
};

// One level: a fresh namespace and server, `uploads` uploads, their checks; the figure's
// part, or nullopt when the case could not run (skipped, or the server did not start).
// The time bound is checked only when `check_time` (the long mode, a documented bounded
// run): in ctest's fast mode the machine may be loaded by anything, so there time is a
// figure, and only what load cannot excuse (every upload committed intact) is checked.
std::optional<std::string> RunLevel(const Level& level, int uploads, const std::string& blob,
                                    int subnet, bool check_time, Report& report) {
  testing::VethNamespaceOptions link{.subnet = fmt::format("10.214.{}", subnet),
                                 .drop_percent = level.loss_percent};
  if (level.kernel_tbf) {
    link.tbf_rate_mbps = kRateBitsPerS / 1e6;
    link.shape_ns_end = true;
  }
  testing::VethNamespace ns(link);
  if (!ns.error().empty()) {
    report.Skip(fmt::format("F3 {} % loss, {}", level.loss_percent, level.pacing()), ns.error());
    return std::nullopt;
  }
  ServerSetup setup;
  setup.robots = uploads + 1;
  setup.listen_host = ns.host_address();
  setup.handshake_timeout_s = 2;  // fedec-server's default, not the attack suites' 1 s.
  auto server = LiveServer::Create("loss", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "F3: start on the veth")) {
    return std::nullopt;
  }
  LossRun run =
      UploadThroughLoss(**server, ns, 1, uploads, blob, level.kernel_tbf ? 0 : kRateBitsPerS);
  const std::string what = fmt::format("F3: {} % loss, {}", level.loss_percent, level.pacing());
  report.Check(run.committed == uploads && run.intact == uploads,
               fmt::format("{}: {}/{} uploads committed, {} intact{}", what, run.committed, uploads,
                           run.intact,
                           run.first_error.empty() ? "" : "; first failure: " + run.first_error));
  const double ideal_s = double(blob.size()) * 8 / kRateBitsPerS;
  const double worst_s = base::Quantile(run.seconds, 1.0);
  const double p50 = base::Quantile(run.seconds, 0.5);
  // The robot's own pacing is held to the bound, at the median: single uploads may take
  // about 1 s more (TCP's initial RTO: a lost SYN or SYN-ACK), counted in the figure.
  // Under the kernel tbf the bottleneck is TCP's own, whose loss response is the figure.
  if (check_time && !level.kernel_tbf) {
    report.Check(p50 <= 1.5 * ideal_s,
                 fmt::format("{}: median upload {:.2f} s <= 1.5 x the {:.2f} s of 12 Mbit/s", what,
                             p50, ideal_s));
  }
  const auto slow = std::count_if(run.seconds.begin(), run.seconds.end(),
                                  [&](double t) { return t > 1.5 * ideal_s; });
  return fmt::format(
      "{} %: {}/{} committed intact, p50/max {:.2f}/{:.2f} s = {:.2f} Mbit/s, {} "
      "over 1.5x, {} reconnects{}",
      level.loss_percent, run.intact, uploads, p50, worst_s,
      p50 > 0 ? blob.size() * 8 / p50 / 1e6 : 0, slow, run.retries,
      run.drops.empty() ? "" : " (" + run.drops + ")");
}

}  // namespace

void RunPacketLossSuite(const RunOptions& options, Report& report) {
  if (std::string why = testing::VethNamespace::WhyUnavailable(/*need_nft=*/true); !why.empty()) {
    report.Skip("F3 packet loss through nftables in a netns", why);
    return;
  }
  const int uploads = options.Count(2, 10);
  const std::string blob = ValidBlob(81);
  int subnet = static_cast<int>(getpid() % 150);
  for (const bool kernel_tbf : {false, true}) {
    std::string text = fmt::format(
        "{} uploads of {} KB per level from a netns over veth to the live server, 12 Mbit/s "
        "by the {} (ideal {:.2f} s), nft numgen drop both ways: ",
        uploads, blob.size() / 1000, Level{0, kernel_tbf}.pacing(),
        double(blob.size()) * 8 / kRateBitsPerS);
    for (const double loss : {0.0, 1.0, 5.0}) {
      std::optional<std::string> part =
          RunLevel({loss, kernel_tbf}, uploads, blob, subnet++, options.long_mode, report);
      if (!part) return;
      text += (loss > 0 ? "; " : "") + *part;
    }
    report.Figure("Loss", text);
  }
}

}  // namespace fedec::reliability
