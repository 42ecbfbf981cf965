// RELIABILITY.md C7 (long mode): the server is down for 60 s while real fedec-robot
// daemons (on a `fedec synth` fleet) train and try to upload; after it returns, every
// robot must reconnect within MAX_BACKOFF (30 s) + 5 s and the round must close with all
// of them.
#include <sys/wait.h>

#include <cstdlib>
#include <thread>

#include "common/base/stats.h"
#include "fmt/format.h"
#include "proto_bin/key_files.h"
#include "tests/support/daemon_args.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;
const std::string kBin = FEDEC_BINARY_DIR;

}  // namespace

void RunOutageSuite(const RunOptions& options, Report& report) {
  if (!options.long_mode) {
    report.Skip("C7 server down 60 s", "long mode only (a 60 s outage plus backoff)");
    return;
  }
  const int n = 3;
  ServerSetup setup;
  setup.robots = n + 1;
  setup.expected_robots = n;
  setup.min_robots = n;
  setup.embedding_dim = 65;  // The robots' imagestats embeddings.
  auto server = LiveServer::Create("outage", setup);
  if (!report.Check(server.ok(), "C7: create")) return;
  LiveServer& s = **server;
  const std::string synth = fmt::format(
      "{}/tools/fedec/fedec synth --out {}/fleet --robots {} --samples-min 40 --samples-max 48 "
      "--seed 11 > {}/synth.log 2>&1", kBin, s.dir(), n, s.dir());
  if (!report.Check(std::system(synth.c_str()) == 0, "C7: fedec synth")) return;
  if (!report.Check(s.Start().ok(), "C7: start")) return;
  std::vector<testing::DaemonProcess> robots;
  for (int r = 1; r <= n; ++r) {
    const std::string key = fmt::format("{}/{}.key", s.dir(), s.robot(r));
    (void)proto::WriteRobotKeyFile(key, {s.robot(r), s.key(r)});
    testing::RobotFlags f;
    f.id = s.robot(r);
    f.key_file = key;
    f.server = fmt::format("127.0.0.1:{}", s.port());
    f.data = fmt::format("{}/fleet/robot-{:02d}", s.dir(), r);
    f.state_dir = fmt::format("{}/{}", s.dir(), s.robot(r));
    f.local_epochs = 1;
    f.batch = 16;
    f.rounds = 1;
    StatusOr<testing::DaemonProcess> p = testing::DaemonProcess::Start(
        s.robot(r), kBin + "/robot/fedec-robot", testing::RobotArgv(f), s.dir());
    if (!report.Check(p.ok(), "C7: start robot")) return;
    robots.push_back(std::move(*p));
  }
  s.Kill();
  std::this_thread::sleep_for(std::chrono::seconds(60));  // The outage itself.
  if (!report.Check(s.Start().ok(), "C7: restart after 60 s")) return;
  const auto back = SteadyClock::now();
  std::vector<double> reconnect_s;
  bool closed = false;
  std::vector<bool> seen(n + 1, false);
  while (SteadyClock::now() - back < std::chrono::seconds(120) && !closed) {
    StatusOr<nlohmann::json> st = s.StatusJson();
    if (st.ok()) {
      for (const auto& r : (*st)["robots"]) {
        const int index = std::stoi(r["id"].get<std::string>().substr(1));
        if (index >= 1 && index <= n && !seen[index] && r["bytes_received"].get<int64_t>() > 0) {
          seen[index] = true;
          reconnect_s.push_back(std::chrono::duration<double>(SteadyClock::now() - back).count());
        }
      }
      closed = (*st)["latest_closed_round"] == 1;
    }
    std::this_thread::sleep_for(milliseconds(100));
  }
  int clean = 0;
  for (auto& p : robots) {
    StatusOr<int> exit = p.WaitForExit(milliseconds(120000));
    clean += exit.ok() && WIFEXITED(*exit) && WEXITSTATUS(*exit) == 0;
  }
  const double worst = base::Quantile(reconnect_s, 1.0);
  report.Check(closed && clean == n && static_cast<int>(reconnect_s.size()) == n && worst <= 35,
               fmt::format("C7: {} robots back within {:.1f} s (<= 30 s backoff + 5 s), round "
                           "closed {}, {} clean exits", reconnect_s.size(), worst, closed, clean));
  report.Figure("Outage", fmt::format("server down 60 s while {} fedec-robot daemons trained and "
                                      "retried: first upload bytes after the return at p50/max "
                                      "{:.1f}/{:.1f} s (MAX_BACKOFF 30 s), round closed: {}, "
                                      "{}/{} robots exited 0",
                                      n, base::Quantile(reconnect_s, 0.5), worst, closed, clean, n));
}

}  // namespace fedec::reliability
