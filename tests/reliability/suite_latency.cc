// RELIABILITY.md F3, latency: uploads at 12 Mbit/s (the session's token bucket) through
// the fault proxy delaying each direction by 50 +- 10 ms, an RTT of 100 +- 20 ms
// (delay_line.h: this kernel has no netem), and the same with 1 % packet loss on a veth
// link in front of the proxy (a netns with nft `numgen` drop as in the L suite; root
// only, skipped with the reason otherwise), against a clean baseline on loopback.
//
// Each round is `robots` robots uploading at once, the whole round of a live server that
// expects exactly them (fedavg, so every upload counted is a member of the one cluster),
// with the round deadline an operator would choose from the transfer model below: 1.5 x
// predicted + 1 s. Every upload must commit (the server verifies its SHA-256 at the
// commit) and be counted in its round: none refused with STALE_ROUND, each round closed
// with all of them, i.e. no spurious exclusion. In the long mode the deadline is the
// chosen one and the median upload must take <= 1.5 x its predicted time; in the fast
// mode (ctest, CI under load runs at half speed) the deadline is 10x the chosen one and
// times are figures only.
//
// The transfer model: T = 5 RTT + bytes x 8 / min(rate, window / RTT). TCP's connect,
// HELLO/CHALLENGE, AUTH/AUTH_OK, UPLOAD_BEGIN/CHUNK_ACK and the last chunk's ACK each
// cost one RTT; the blob streams at the bucket's rate unless the 4-chunk window is
// smaller than the bandwidth-delay product. Through the proxy the first of the five is
// not paid (its own accept answers the robot's SYN), so the model is a little pessimistic
// there.
//
// What the combined case is not: the proxy ends the robot's TCP connection, so the lossy
// leg (robot -> proxy over the veth) has the veth's sub-millisecond RTT and its
// retransmissions do not wait 100 ms; the case is loss and latency on one path, not TCP's
// loss recovery at a 100 ms RTT (that needs a delay inside the kernel).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <optional>
#include <random>
#include <thread>

#include "common/base/stats.h"
#include "tests/support/veth_namespace.h"
#include "tests/reliability/fault_proxy.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

constexpr double kRateBitsPerS = 12e6;
constexpr uint32_t kChunk = 64 * 1024;
constexpr LinkDelay kOneWay{milliseconds(50), milliseconds(10)};  // RTT 100 +- 20 ms.

struct PathSpec {
  const char* name;
  bool delayed;         // Through the proxy's delay lines.
  double loss_percent;  // On a veth in front of the proxy; needs root.
};

double PredictedSeconds(size_t bytes, double rtt_s) {
  const double window_bits = 8.0 * proto::kDefaultWindowChunks * kChunk;
  const double rate = rtt_s > 0 ? std::min(kRateBitsPerS, window_bits / rtt_s) : kRateBitsPerS;
  return 5 * rtt_s + static_cast<double>(bytes) * 8 / rate;
}

struct PathRun {
  std::vector<double> seconds;
  int uploads = 0;
  int committed = 0;
  int counted = 0;  // Members of the closed rounds' cluster.
  int stale = 0;    // Refused with STALE_ROUND: excluded by the deadline.
  int rounds_closed = 0;
  std::string first_error;
};

// Robots 1..robots upload `blob` at once for `round` through `via`, each from its own
// thread, inside the namespace `netns_fd` when it is >= 0.
void UploadRound(const LiveServer& s, const base::HostPort& via, int netns_fd, int robots,
                 int64_t round, const std::string& blob, PathRun& run) {
  std::vector<UploadOutcome> outcomes(static_cast<size_t>(robots));
  std::vector<std::thread> threads;
  for (int i = 0; i < robots; ++i) {
    threads.emplace_back([&, i] {
      UploadOutcome& out = outcomes[static_cast<size_t>(i)];
      if (netns_fd >= 0 && !testing::EnterNetworkNamespace(netns_fd)) {
        out.status = InternalError(fmt::format("setns into the netns: errno {}", errno));
        return;
      }
      proto::SessionOptions options;
      options.send_rate_bits_per_s = kRateBitsPerS;
      options.io_timeout = std::chrono::seconds(10);
      out = UploadVia(s, via, i + 1, static_cast<uint64_t>(round), blob, kChunk, options);
    });
  }
  for (std::thread& t : threads) t.join();
  for (const UploadOutcome& o : outcomes) {
    ++run.uploads;
    if (o.status.ok()) {
      ++run.committed;
      run.seconds.push_back(o.seconds);
      continue;
    }
    run.stale += o.status.code() == StatusCode::kFailedPrecondition;
    if (run.first_error.empty()) run.first_error = o.status.ToString();
  }
}

// The proxy's delay seen through a real session: the HELLO/CHALLENGE and AUTH/AUTH_OK
// exchanges of `trials` handshakes as robot 0, in seconds. (The proxy's own accept
// answers the SYN, so TCP's connect is not delayed.)
std::vector<double> HandshakeSeconds(const LiveServer& s, const base::HostPort& via, int netns_fd,
                                     int trials) {
  std::vector<double> seconds;
  std::thread probe([&] {
    if (netns_fd >= 0 && !testing::EnterNetworkNamespace(netns_fd)) return;
    for (int i = 0; i < trials; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      proto::SessionOptions options;
      options.connect_timeout = milliseconds(3000);
      if (!proto::ClientSession::Connect(via, s.robot(0), s.key(0), options).ok()) continue;
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  });
  probe.join();
  return seconds;
}

// Waits (bounded) for `round` to close; adds its cluster's members to run.counted.
void CountClosedRound(const LiveServer& s, int64_t round, milliseconds timeout, PathRun& run) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    StatusOr<nlohmann::json> st = s.StatusJson();
    if (st.ok() && (*st)["latest_closed_round"] == round) {
      ++run.rounds_closed;
      for (const auto& cluster : (*st)["clusters"]) run.counted += cluster["members"].size();
      return;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (run.first_error.empty()) run.first_error = fmt::format("round {} did not close", round);
}

// A path's pieces: the namespace (loss), the live server, the proxy (delay).
struct Rig {
  std::optional<testing::VethNamespace> ns;
  std::unique_ptr<LiveServer> server;
  std::unique_ptr<FaultProxy> proxy;
  int netns_fd() const { return ns ? ns->fd() : -1; }
  base::HostPort via() const { return proxy ? proxy->address() : server->address(); }
};

// Makes `rig` for `path`; false (with a skip or a failed check) when it cannot run.
bool MakeRig(const PathSpec& path, const ServerSetup& setup, uint64_t seed, int subnet,
             Report& report, Rig& rig) {
  const std::string what = fmt::format("F3 {}", path.name);
  if (path.loss_percent > 0) {
    if (std::string why = testing::VethNamespace::WhyUnavailable(/*need_nft=*/true); !why.empty()) {
      report.Skip(what, why);
      return false;
    }
    rig.ns.emplace(testing::VethNamespaceOptions{.subnet = fmt::format("10.215.{}", subnet),
                                             .drop_percent = path.loss_percent});
    if (!rig.ns->error().empty()) {
      report.Skip(what, rig.ns->error());
      return false;
    }
  }
  auto server = LiveServer::Create("latency", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), what + ": server starts")) {
    return false;
  }
  rig.server = std::move(*server);
  if (path.delayed) {
    auto started =
        FaultProxy::Start(rig.server->address(), rig.ns ? rig.ns->host_address() : "127.0.0.1");
    if (!report.Check(started.ok(), what + ": proxy starts")) return false;
    rig.proxy = std::move(*started);
    rig.proxy->SetDefaultPlan({.up_delay = kOneWay, .down_delay = kOneWay, .delay_seed = seed});
  }
  return true;
}

// One path: a fresh server (and proxy, and namespace), `rounds` rounds of `robots`
// uploads, the checks; the figure's part, or nullopt when it could not run.
std::optional<std::string> RunPath(const PathSpec& path, const RunOptions& options,
                                   const std::string& blob, int subnet, Report& report) {
  const int robots = 4, rounds = options.Count(1, 10);
  const double predicted_s = PredictedSeconds(blob.size(), path.delayed ? 0.1 : 0);
  const double chosen_deadline_s = 1.5 * predicted_s + 1;
  ServerSetup setup;
  setup.robots = robots + 1;
  setup.expected_robots = robots;
  setup.min_robots = robots;
  setup.round_deadline_s = options.long_mode ? chosen_deadline_s : 10 * chosen_deadline_s;
  setup.handshake_timeout_s = 2;  // fedec-server's default.
  setup.extra_args = {"--clustering", "fedavg"};
  const std::string what = fmt::format("F3 {}", path.name);
  Rig rig;
  if (!MakeRig(path, setup, options.seed, subnet, report, rig)) return std::nullopt;
  const LiveServer& s = *rig.server;
  const std::optional<testing::VethNamespace>& ns = rig.ns;
  const base::HostPort via = rig.via();
  std::string rtt_text;
  if (path.delayed) {
    // Two exchanges, each at least 2 x (mean - jitter): a lower bound, which load cannot
    // break, so it is checked in every mode.
    const std::vector<double> hs = HandshakeSeconds(s, via, ns ? ns->fd() : -1, 5);
    const double floor_s = 4 * std::chrono::duration<double>(kOneWay.mean - kOneWay.jitter).count();
    const double fastest = hs.empty() ? 0 : *std::min_element(hs.begin(), hs.end());
    report.Check(hs.size() == 5 && fastest >= floor_s,
                 fmt::format("{}: {}/5 handshakes through the proxy, fastest {:.3f} s >= {:.3f} s",
                             what, hs.size(), fastest, floor_s));
    rtt_text = fmt::format(", handshake (2 RTT) p50 {:.3f} s", base::Quantile(hs, 0.5));
  }
  PathRun run;
  for (int64_t round = 1; round <= rounds; ++round) {
    UploadRound(s, via, ns ? ns->fd() : -1, robots, round, blob, run);
    CountClosedRound(
        s, round, milliseconds(static_cast<int64_t>(setup.round_deadline_s * 1000) + 10000), run);
  }
  report.Check(run.committed == run.uploads && run.counted == run.uploads && run.stale == 0 &&
                   run.rounds_closed == rounds,
               fmt::format("{}: {}/{} uploads committed, {} counted in {}/{} closed rounds, {} "
                           "refused as stale (round deadline {:.1f} s){}",
                           what, run.committed, run.uploads, run.counted, run.rounds_closed, rounds,
                           run.stale, setup.round_deadline_s,
                           run.first_error.empty() ? "" : "; first failure: " + run.first_error));
  const double p50 = base::Quantile(run.seconds, 0.5), p95 = base::Quantile(run.seconds, 0.95);
  if (options.long_mode) {
    report.Check(p50 <= 1.5 * predicted_s,
                 fmt::format("{}: median upload {:.2f} s <= 1.5 x the predicted {:.2f} s", what,
                             p50, predicted_s));
  }
  const auto slow = std::count_if(run.seconds.begin(), run.seconds.end(),
                                  [&](double t) { return t > 1.5 * predicted_s; });
  return fmt::format(
      "{}: {}/{} committed and counted, p50/p95 {:.2f}/{:.2f} s (predicted {:.2f} s, {} over "
      "1.5x; deadline {:.1f} s{}){}",
      path.name, run.counted, run.uploads, p50, p95, predicted_s, slow, setup.round_deadline_s,
      rtt_text, ns ? " (" + ns->DropCounters() + ")" : "");
}

// The Transfer figure's 100 MiB model (long mode): `robots` robots at once, random bytes.
// The server answers the last chunk only after the whole blob is durable and its SHA-256
// matched: with a model, CHUNK_ACK{total}; with random bytes, REJECTED_UPDATE (not a
// model), which ends the transfer just as well. A sha256 mismatch would be a failure.
std::optional<std::string> LargeTransfer(const PathSpec& path, const RunOptions& options,
                                         const std::string& blob, int subnet, Report& report) {
  const int robots = 4;
  ServerSetup setup;
  setup.robots = robots + 1;
  setup.handshake_timeout_s = 2;
  Rig rig;
  if (!MakeRig(path, setup, options.seed, subnet, report, rig)) return std::nullopt;
  std::vector<UploadOutcome> outcomes(static_cast<size_t>(robots));
  std::vector<std::thread> threads;
  for (int i = 0; i < robots; ++i) {
    threads.emplace_back([&, i] {
      UploadOutcome& out = outcomes[static_cast<size_t>(i)];
      if (rig.netns_fd() >= 0 && !testing::EnterNetworkNamespace(rig.netns_fd())) {
        out.status = InternalError(fmt::format("setns into the netns: errno {}", errno));
        return;
      }
      proto::SessionOptions session;
      session.send_rate_bits_per_s = kRateBitsPerS;
      session.io_timeout = std::chrono::seconds(20);
      out = UploadVia(*rig.server, rig.via(), i + 1, 1, blob, kChunk, session);
    });
  }
  for (std::thread& t : threads) t.join();
  std::vector<double> seconds;
  std::string first_error;
  for (const UploadOutcome& o : outcomes) {
    const bool whole = o.status.ok() || (o.status.code() == StatusCode::kInvalidArgument &&
                                         o.status.message().find("sha256") == std::string::npos);
    if (whole) {
      seconds.push_back(o.seconds);
    } else if (first_error.empty()) {
      first_error = o.status.ToString();
    }
  }
  const double predicted_s = PredictedSeconds(blob.size(), path.delayed ? 0.1 : 0);
  const double p50 = base::Quantile(seconds, 0.5), p95 = base::Quantile(seconds, 0.95);
  const std::string what = fmt::format("F3 100 MiB, {}", path.name);
  report.Check(
      static_cast<int>(seconds.size()) == robots,
      fmt::format("{}: {}/{} transfers answered after the last byte{}", what, seconds.size(),
                  robots, first_error.empty() ? "" : "; first failure: " + first_error));
  report.Check(
      p50 <= 1.5 * predicted_s,
      fmt::format("{}: median {:.1f} s <= 1.5 x the predicted {:.1f} s", what, p50, predicted_s));
  return fmt::format("{}: {}/{} complete, p50/p95 {:.1f}/{:.1f} s (predicted {:.1f} s){}",
                     path.name, seconds.size(), robots, p50, p95, predicted_s,
                     rig.ns ? " (" + rig.ns->DropCounters() + ")" : "");
}

}  // namespace

void RunLatencySuite(const RunOptions& options, Report& report) {
  const std::string blob = ValidBlob(83);
  const PathSpec paths[] = {{"clean loopback", false, 0},
                            {"RTT 100 +- 20 ms (proxy)", true, 0},
                            {"RTT 100 +- 20 ms + 1 % loss (netns)", true, 1}};
  std::string text = fmt::format(
      "rounds of 4 robots uploading {} KB at once at 12 Mbit/s (app bucket), {} round(s) per "
      "path, deadline 1.5x predicted + 1 s{}: ",
      blob.size() / 1000, options.Count(1, 10), options.long_mode ? "" : " (x10 in fast mode)");
  int subnet = static_cast<int>(getpid() % 200);
  bool first = true;
  for (const PathSpec& path : paths) {
    std::optional<std::string> part = RunPath(path, options, blob, subnet++, report);
    if (!part) continue;
    text += (first ? "" : "; ") + *part;
    first = false;
  }
  report.Figure("Latency", text);
  if (!options.long_mode) {
    report.Skip("F3 100 MiB transfers, clean and at 100 ms RTT + 1 % loss", "long mode only");
    return;
  }
  std::string big(size_t{100} << 20, '\0');
  std::mt19937_64 rng(options.seed);
  for (char& c : big) c = static_cast<char>(rng());
  std::string transfer = "100 MiB, 4 robots at once at 12 Mbit/s each: ";
  first = true;
  for (const PathSpec& path : {paths[0], paths[2]}) {
    std::optional<std::string> part = LargeTransfer(path, options, big, subnet++, report);
    if (!part) continue;
    transfer += (first ? "" : "; ") + *part;
    first = false;
  }
  report.Figure("Transfer", transfer);
}

}  // namespace fedec::reliability
