// RELIABILITY.md C9: rounds of n robots with random faults — a connection reset at a
// random byte (through the FaultProxy) and a resumed retry, a duplicate upload, a robot
// missing the round — while RSS and descriptors are watched. Every round must close
// (aggregated early when all are in, at its deadline otherwise) and every acknowledged
// upload must be stored with its sha256.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>

#include "common/base/files.h"
#include "proto_bin/blob_format.h"
#include "tests/reliability/fault_proxy.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

enum class Fault { kNone, kReset, kDuplicate, kDropout };

struct RobotRound {
  Fault fault = Fault::kNone;
  bool acked = false;
};

// One robot's round: its fault, then (unless it dropped out) a complete upload.
RobotRound PlayRobot(const LiveServer& s, FaultProxy& proxy, int robot, int64_t round,
                     const std::string& blob, Fault fault, int64_t reset_at) {
  RobotRound out{fault, false};
  if (fault == Fault::kDropout) return out;
  const uint32_t chunk = 128 * 1024;
  if (fault == Fault::kReset) {
    proxy.Queue({reset_at, -1, -1});
    (void)UploadVia(s, proxy.address(), robot, static_cast<uint64_t>(round), blob, chunk, {});
  }
  UploadOutcome o = UploadAs(s, robot, static_cast<uint64_t>(round), blob, chunk);
  if (fault == Fault::kDuplicate && o.status.ok()) {
    o = UploadAs(s, robot, static_cast<uint64_t>(round), blob, chunk);
  }
  out.acked = o.status.ok();
  return out;
}

// What the server logged about its memory after `round` closed and its arenas were
// trimmed (server_daemon.cc), waiting up to 2 s for the line; "?" if it did not come.
std::string MemoryLineAfter(const LiveServer& s, int64_t round) {
  const std::string key = fmt::format("memory after round {}: ", round);
  for (int i = 0; i < 100; ++i) {
    const std::string tail = s.LogTail(256 * 1024);
    const size_t at = tail.rfind(key);
    if (at != std::string::npos) {
      const size_t end = tail.find('\n', at);
      return tail.substr(at + key.size(),
                         end == std::string::npos ? end : end - at - key.size());
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  return "?";
}

// The "X MiB of it mapped blocks" of a memory line, in KiB (0 if absent): blocks of 256 KiB
// and more, mmapped and unmapped whole (the cluster models the server caches, one per
// cluster of the last round, and the buffers of uploads in flight), so they cannot leak
// or fragment; RSS without them is where a leak or arena growth would show.
int64_t MappedKib(const std::string& memory_line) {
  const size_t at = memory_line.find(" MiB of it mapped blocks");
  if (at == std::string::npos) return 0;
  const size_t open = memory_line.rfind('(', at);
  if (open == std::string::npos) return 0;
  return static_cast<int64_t>(std::atof(memory_line.c_str() + open + 1) * 1024);
}

// The median of rss_by_round over rounds [first, last] (1-based, clamped to the run).
int64_t MedianKib(const std::vector<int64_t>& rss_by_round, int64_t first, int64_t last) {
  std::vector<int64_t> window;
  for (int64_t r = std::max<int64_t>(first, 1);
       r <= std::min<int64_t>(last, static_cast<int64_t>(rss_by_round.size())); ++r) {
    window.push_back(rss_by_round[static_cast<size_t>(r - 1)]);
  }
  if (window.empty()) return 0;
  std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
  return window[window.size() / 2];
}

}  // namespace

void RunSoakSuite(const RunOptions& options, Report& report) {
  const int rounds = options.Count(6, 200), n = options.Count(6, 20);
  ServerSetup setup;
  setup.robots = n + 1;
  setup.expected_robots = n;
  setup.min_robots = std::max(1, n / 2);
  setup.round_deadline_s = 3;
  auto server = LiveServer::Create("soak", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "C9: start")) return;
  LiveServer& s = **server;
  auto proxy = FaultProxy::Start(s.address());
  if (!report.Check(proxy.ok(), "C9: proxy")) return;
  std::vector<std::string> blobs;
  for (int r = 0; r <= n; ++r) blobs.push_back(ValidBlob(500 + static_cast<uint64_t>(r)));
  std::mt19937_64 rng(options.seed);
  int faults = 0, closed = 0, lost = 0;
  int64_t rss_early = 0, rss_end = 0, rss_min = 0, rss_max = 0;
  int fd_early = 0, fd_end = 0;
  std::string memory_early = "?", memory_end = "?";
  std::vector<int64_t> rss_by_round, unmapped_by_round;
  const int fd_idle = s.FdCount();
  const double dropout_p = options.long_mode ? 0.01 : 0.05;
  for (int64_t round = 1; round <= rounds; ++round) {
    std::vector<Fault> plan(static_cast<size_t>(n + 1), Fault::kNone);
    std::vector<int64_t> reset_at(plan.size(), -1);
    for (int r = 1; r <= n; ++r) {
      const double u = std::uniform_real_distribution<>(0, 1)(rng);
      Fault& f = plan[static_cast<size_t>(r)];
      f = u < dropout_p ? Fault::kDropout : u < 0.15 ? Fault::kReset : u < 0.25 ? Fault::kDuplicate : Fault::kNone;
      reset_at[static_cast<size_t>(r)] = static_cast<int64_t>(rng() % blobs[1].size());
      faults += f != Fault::kNone;
    }
    std::vector<RobotRound> results(plan.size());
    std::vector<std::thread> threads;
    for (int r = 1; r <= n; ++r) {
      threads.emplace_back([&, r] {
        results[static_cast<size_t>(r)] = PlayRobot(s, **proxy, r, round, blobs[static_cast<size_t>(r)],
                                                    plan[static_cast<size_t>(r)], reset_at[static_cast<size_t>(r)]);
      });
    }
    for (auto& t : threads) t.join();
    bool next = false;
    for (int i = 0; i < 500 && !next; ++i) {
      StatusOr<nlohmann::json> st = s.StatusJson();
      next = st.ok() && (*st)["round"] == round + 1;
      if (!next) std::this_thread::sleep_for(milliseconds(20));
    }
    closed += next;
    report.Check(next, fmt::format("C9: round {} closed", round));
    for (int r = 1; r <= n; ++r) {
      if (!results[static_cast<size_t>(r)].acked) continue;
      StatusOr<std::string> stored =
          base::ReadFile(fmt::format("{}/uploads/{}/{}.blob", s.state_dir(), round, s.robot(r)));
      const bool ok = stored.ok() && proto::Sha256Of(*stored) == proto::Sha256Of(blobs[static_cast<size_t>(r)]);
      lost += !ok;
    }
    // RSS is sampled where the server has finished the round: closed, arenas trimmed,
    // its memory logged. Sampled as soon as the next round showed in the status, it
    // raced that work: a 200 x 20 run read 16.0-21.9 MiB and +7 % at the last round
    // while the server's own account (allocated, SQLite, free in the arenas) stayed flat.
    const std::string memory = MemoryLineAfter(s, round);
    for (int i = 0; i < 150 && s.FdCount() > fd_idle; ++i) {
      std::this_thread::sleep_for(milliseconds(20));  // Connections still closing.
    }
    const int64_t rss = s.RssKib();
    rss_by_round.push_back(rss);
    unmapped_by_round.push_back(rss - MappedKib(memory));
    if (round == std::max<int64_t>(2, rounds / 10)) {
      rss_early = rss_min = rss_max = rss;
      fd_early = s.FdCount();
      memory_early = memory;
    } else if (rss_early > 0) {
      rss_min = std::min(rss_min, rss);
      rss_max = std::max(rss_max, rss);
    }
    rss_end = rss;
    memory_end = memory;
    if (!next) break;
  }
  fd_end = s.FdCount();
  report.Check(s.running(), "C9: the server survived the soak");
  report.Check(lost == 0, fmt::format("C9: {} ACKed uploads missing or corrupt", lost));
  const double drift_pct = rss_early > 0 ? 100.0 * (rss_end - rss_early) / rss_early : 0;
  // A sample can still catch a connection the server is finishing (a reset upload's
  // buffers and decoder: +3-4 MiB for that moment, its own account shows it), so the
  // criterion compares the RSS of the rounds around round 20 with that of the last ones,
  // each the median of a window of rounds / 10 rounds (11-30 and 181-200).
  const int64_t r20 = std::max(2, rounds / 10), window = std::max(1, rounds / 10);
  const int64_t med_early = MedianKib(rss_by_round, r20 - (window - 1) / 2, r20 + window / 2);
  const int64_t med_end = MedianKib(rss_by_round, rounds - window + 1, rounds);
  const double med_drift_pct = med_early > 0 ? 100.0 * (med_end - med_early) / med_early : 0;
  const int64_t unmapped_early =
      MedianKib(unmapped_by_round, r20 - (window - 1) / 2, r20 + window / 2);
  const int64_t unmapped_end = MedianKib(unmapped_by_round, rounds - window + 1, rounds);
  const double unmapped_drift_pct =
      unmapped_early > 0 ? 100.0 * (unmapped_end - unmapped_early) / unmapped_early : 0;
  if (options.long_mode) {
    report.Check(std::abs(med_drift_pct) < 5,
                 fmt::format("C9: RSS drift {:+.1f} % (medians of rounds {}-{} and {}-{}) is "
                             "within 5 %", med_drift_pct, r20 - (window - 1) / 2, r20 + window / 2,
                             rounds - window + 1, rounds));
  }
  report.Figure("Soak",
                fmt::format("{} rounds x {} robots, {} injected faults (resets at random bytes, "
                            "duplicates, dropouts): {} crashes, {}/{} rounds closed, {} ACKed "
                            "uploads lost; RSS after each round (once the server logged it): median of "
                            "rounds {}-{} {} KiB -> of rounds {}-{} {} KiB (drift {:+.1f} %), without "
                            "the mapped blocks (cached cluster models, buffers in flight) {} -> {} "
                            "KiB ({:+.1f} %); single "
                            "samples {} -> {} KiB (drift {:+.1f} % from round {}; range {}-{} KiB "
                            "over those rounds); fds {} -> {}; the server's own account "
                            "after round {}: {}; at the end: {}",
                            rounds, n, faults, s.running() ? 0 : 1,
                            closed, rounds, lost, r20 - (window - 1) / 2, r20 + window / 2,
                            med_early, rounds - window + 1, rounds, med_end, med_drift_pct,
                            unmapped_early, unmapped_end, unmapped_drift_pct,
                            rss_early, rss_end, drift_pct,
                            std::max(2, rounds / 10), rss_min, rss_max, fd_early, fd_end,
                            std::max(2, rounds / 10), memory_early, memory_end));
}

}  // namespace fedec::reliability
