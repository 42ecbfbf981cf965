// A10's second half: a connection flood at the server's descriptor limit. The server's
// RLIMIT_NOFILE is lowered (prlimit) after READY, so that its configured max_connections
// (4096 by default) is far above what it can hold; then more silent connections arrive
// than it has descriptors, while a robot that authenticated before the flood uploads.
//
// Pass criteria (RELIABILITY.md A10): the server stays alive and does not spin on
// accept (its CPU time over the flood is reported; the bound is checked in long mode),
// every flood connection is refused or closed rather than left hanging, the authenticated
// robot's upload commits (its chunk files need descriptors too), and the server's
// descriptor count returns to its baseline within 10 s after the flood ends (reported;
// checked in long mode, where the machine is assumed quiet).
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tests/support/process_sample.h"
#include "common/base/stats.h"
#include "fmt/format.h"
#include "proto_bin/upload.h"
#include "tests/reliability/connection_flood.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Descriptors left above the server's baseline: a few connections' worth, so that the
// flood, not the server's own files, is what reaches the limit.
constexpr int kHeadroomFds = 40;

// utime + stime of `pid` in seconds, -1 when unreadable.
double CpuSeconds(pid_t pid) {
  StatusOr<testing::ProcessSample> sample = testing::SampleProcess(pid);
  return sample.ok() ? sample->cpu_s : -1;
}

// Waits up to `timeout` for the server's descriptor count to come down to `target`;
// the seconds it took, or -1.
double WaitForFds(const LiveServer& s, int target, milliseconds timeout) {
  const auto start = Clock::now();
  while (Clock::now() - start < timeout) {
    if (s.FdCount() <= target) {
      return std::chrono::duration<double>(Clock::now() - start).count();
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
  return -1;
}

}  // namespace

void RunFdLimitSuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 2;
  auto created = LiveServer::Create("fdlimit", setup);
  if (!report.Check(created.ok() && (*created)->Start().ok(), "A10 fd limit: server starts")) {
    return;
  }
  LiveServer& s = **created;
  const int fds0 = s.FdCount();
  const rlimit limit{static_cast<rlim_t>(fds0 + kHeadroomFds),
                     static_cast<rlim_t>(fds0 + kHeadroomFds)};
  if (prlimit(s.pid(), RLIMIT_NOFILE, &limit, nullptr) != 0) {
    report.Skip("A10 fd limit",
                fmt::format("prlimit(RLIMIT_NOFILE) on pid {}: errno {}", s.pid(), errno));
    return;
  }
  // The robot authenticates before the flood; its upload runs through it.
  StatusOr<proto::ClientSession> session = s.Connect(1);
  if (!report.Check(session.ok(), "A10 fd limit: robot authenticates before the flood")) return;

  const int silent = options.Count(4, 12) * kHeadroomFds;
  const double cpu0 = CpuSeconds(s.pid());
  const auto flood_start = Clock::now();
  FloodResult flood;
  std::thread attacker([&] {
    flood =
        RunConnectionFlood(s.address(), 0, silent, milliseconds(200),
                           milliseconds(static_cast<int>(1000 * setup.handshake_timeout_s + 4000)));
  });
  std::this_thread::sleep_for(milliseconds(300));  // Let the flood reach the limit.
  const int fds_flood = s.FdCount();
  const std::string blob = ValidBlob(7);
  const auto upload_start = Clock::now();
  StatusOr<proto::UploadResult> upload = proto::SendUpload(
      *session, proto::MakeUploadBegin(1, s.robot(1), 100, TestEmbedding(1), blob, 64 * 1024),
      blob);
  const double upload_s = std::chrono::duration<double>(Clock::now() - upload_start).count();
  attacker.join();
  const double flood_s = std::chrono::duration<double>(Clock::now() - flood_start).count();
  const double cpu_s = CpuSeconds(s.pid()) - cpu0;
  const double fds_back_s = WaitForFds(s, fds0 + 1, milliseconds(10'000));

  report.Check(s.running(), "A10 fd limit: the server is alive after the flood");
  report.Check(upload.ok(), "A10 fd limit: the authenticated robot's upload commits: " +
                                (upload.ok() ? std::string("ok") : upload.status().ToString()));
  report.Check(flood.closed == flood.opened,
               fmt::format("A10 fd limit: {} connections opened, {} refused, {} closed by the "
                           "server (none left hanging)",
                           flood.opened, flood.refused, flood.closed));
  if (options.long_mode) {
    report.Check(cpu_s < 0.5 * flood_s,
                 fmt::format("A10 fd limit: server CPU {:.2f} s over the {:.1f} s flood (no "
                             "accept spin)",
                             cpu_s, flood_s));
    report.Check(fds_back_s >= 0,
                 fmt::format("A10 fd limit: descriptors back to {} within 10 s", fds0 + 1));
  }
  report.Figure(
      "Fd limit",
      fmt::format("server RLIMIT_NOFILE lowered to {} (baseline {} open, max_connections 4096): "
                  "{} silent connections -> {} refused at connect, {} closed by the server "
                  "(p50/max {:.2f}/{:.2f} s after connect), {} fds at the peak; an authenticated "
                  "robot's {} KB upload during the flood: {} in {:.2f} s; server CPU {:.2f} s "
                  "over {:.1f} s; fds back to baseline {}",
                  fds0 + kHeadroomFds, fds0, silent, flood.refused, flood.closed,
                  base::Quantile(flood.close_s, 0.5), base::Quantile(flood.close_s, 1.0), fds_flood,
                  blob.size() / 1000, upload.ok() ? "committed" : "FAILED", upload_s, cpu_s,
                  flood_s,
                  fds_back_s >= 0 ? fmt::format("{:.2f} s after", fds_back_s)
                                  : std::string("not within 10 s")));
}

}  // namespace fedec::reliability
