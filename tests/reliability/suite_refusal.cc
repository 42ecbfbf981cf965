// The refusal backoff end to end (robot/retry_policy.h, docs/reliability.md, bug 4): a
// real fedec-robot (a `fedec synth` robot's data) against a real fedec-server whose
// --max-model-l2-norm refuses every model it could send, so that each upload ends in
// REJECTED_UPDATE. The robot must wait as its policy says between attempts (first wait
// refused_retry_initial_s, lowered here to 1 s, doubling, each drawn from [b/2, b]), not
// retrain and re-send in a tight loop. Read from both logs (millisecond timestamps):
//   - every delay the robot announces is within its policy's [b/2, b] for that attempt;
//   - the server sees the next attempt no earlier than the announced delay after the
//     previous refusal (a lower bound: load only makes it later, so checked in every mode);
//   - hence at most the policy's number of attempts fit in the window;
//   - SIGTERM during a wait ends the robot cleanly (its wait is sliced).
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <regex>
#include <sstream>
#include <thread>

#include "proto_bin/key_files.h"
#include "tests/support/daemon_args.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
const std::string kBin = FEDEC_BINARY_DIR;
constexpr double kInitialS = 1;  // --refused-retry-initial-s.
constexpr double kMaxS = 600;    // RefusedBackoff's cap.

// "2026-12-13 22:41:07.123 ..." -> seconds since the epoch (the logs' local time, the same
// for both processes), or -1.
double LogTime(const std::string& line) {
  std::tm tm = {};
  int ms = 0;
  if (std::sscanf(line.c_str(), "%d-%d-%d %d:%d:%d.%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) != 7) {
    return -1;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

std::vector<std::string> Lines(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

struct Announced {
  double at_s;
  int in_a_row;
  double delay_s;
};

}  // namespace

void RunRefusalSuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 2;
  setup.embedding_dim = 65;                             // The robot's imagestats embedding.
  setup.extra_args = {"--max-model-l2-norm", "0.001"};  // Every real model is refused.
  auto server = LiveServer::Create("refusal", setup);
  if (!report.Check(server.ok(), "refusal backoff: create")) return;
  LiveServer& s = **server;
  const std::string synth = fmt::format(
      "{}/tools/fedec/fedec synth --out {}/fleet --robots 1 --samples-min 40 --samples-max 40 "
      "--seed 13 > {}/synth.log 2>&1",
      kBin, s.dir(), s.dir());
  if (!report.Check(std::system(synth.c_str()) == 0, "refusal backoff: fedec synth")) return;
  if (!report.Check(s.Start().ok(), "refusal backoff: server starts")) return;
  const std::string key = fmt::format("{}/{}.key", s.dir(), s.robot(1));
  (void)proto::WriteRobotKeyFile(key, {s.robot(1), s.key(1)});
  testing::RobotFlags f;
  f.id = s.robot(1);
  f.key_file = key;
  f.server = fmt::format("127.0.0.1:{}", s.port());
  f.data = s.dir() + "/fleet/robot-01";
  f.state_dir = s.dir() + "/" + s.robot(1);
  f.local_epochs = 1;
  f.batch = 16;
  f.upload_mbps = 1000;
  f.extra = {"--refused-retry-initial-s", fmt::format("{}", kInitialS)};
  StatusOr<testing::DaemonProcess> robot = testing::DaemonProcess::Start(
      s.robot(1), kBin + "/robot/fedec-robot", testing::RobotArgv(f), s.dir());
  if (!report.Check(robot.ok(), "refusal backoff: robot starts")) return;
  const double window_s = options.Count(12, 40);
  const auto t0 = std::chrono::steady_clock::now();
  (void)robot->WaitForExit(milliseconds(static_cast<int64_t>(window_s * 1000)));  // Runs on.
  robot->Signal(SIGTERM);
  const auto term = std::chrono::steady_clock::now();
  StatusOr<int> exit = robot->WaitForExit(milliseconds(20000));
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - term).count();
  report.Check(
      exit.ok() && WIFEXITED(*exit) && WEXITSTATUS(*exit) == 0,
      fmt::format("refusal backoff: SIGTERM during the wait exits 0 (after {:.2f} s)", stop_s));
  const double ran_s = std::chrono::duration<double>(term - t0).count();

  std::vector<double> refused_at;  // Server side.
  for (const std::string& line : Lines(s.LogTail(size_t{16} << 20))) {
    if (line.find("upload rejected, not counted") != std::string::npos) {
      refused_at.push_back(LogTime(line));
    }
  }
  std::vector<Announced> announced;  // Robot side.
  const std::regex next(R"(update refused, (\d+) in a row.*next attempt in ([0-9.]+) s)");
  for (const std::string& line : Lines(robot->LogTail(size_t{16} << 20))) {
    std::smatch m;
    if (std::regex_search(line, m, next)) {
      announced.push_back({LogTime(line), std::stoi(m[1]), std::stod(m[2])});
    }
  }
  // The policy: attempt k (from 1) waits within [b/2, b], b = min(cap, initial x 2^(k-1))
  // (the log rounds the delay to 0.1 s).
  int policy_ok = 0;
  for (size_t k = 0; k < announced.size(); ++k) {
    const double b = std::min(kMaxS, kInitialS * std::pow(2.0, static_cast<double>(k)));
    policy_ok += announced[k].in_a_row == static_cast<int>(k) + 1 &&
                 announced[k].delay_s >= b / 2 - 0.05 && announced[k].delay_s <= b + 0.05;
  }
  // Each next attempt comes no earlier than the announced delay after the refusal.
  int waited = 0;
  std::string gaps;
  for (size_t k = 0; k + 1 < refused_at.size() && k < announced.size(); ++k) {
    const double gap = refused_at[k + 1] - refused_at[k];
    waited += gap >= announced[k].delay_s - 0.05;
    gaps += fmt::format("{}{:.1f}", k == 0 ? "" : ", ", gap);
  }
  // The most attempts the policy allows in the time run: the shortest waits back to back.
  int allowed = 1;
  for (double spent = 0;; ++allowed) {
    spent += std::min(kMaxS, kInitialS * std::pow(2.0, allowed - 1)) / 2;
    if (spent > ran_s) break;
  }
  const int attempts = static_cast<int>(refused_at.size());
  report.Check(attempts >= 2 && static_cast<int>(announced.size()) >= attempts - 1,
               fmt::format("refusal backoff: the server refused {} uploads, the robot announced "
                           "{} waits{}",
                           attempts, announced.size(), attempts >= 2 ? "" : s.LogTail()));
  report.Check(policy_ok == static_cast<int>(announced.size()),
               fmt::format("refusal backoff: {}/{} announced waits within the policy's [b/2, b] "
                           "(b = {} s doubling)",
                           policy_ok, announced.size(), kInitialS));
  const int pairs = std::max(0, std::min(attempts - 1, static_cast<int>(announced.size())));
  report.Check(waited == pairs,
               fmt::format("refusal backoff: {}/{} next attempts came after the announced wait "
                           "(gaps {} s)",
                           waited, pairs, gaps));
  report.Check(attempts <= allowed, fmt::format("refusal backoff: {} attempts in {:.1f} s <= the "
                                                "policy's {}",
                                                attempts, ran_s, allowed));
  std::string delays;
  for (const Announced& a : announced)
    delays += fmt::format("{}{:.1f}", delays.empty() ? "" : ", ", a.delay_s);
  report.Figure(
      "Refusal backoff",
      fmt::format("a real fedec-robot against a fedec-server refusing every update "
                  "(--max-model-l2-norm 0.001), refused_retry_initial_s {} s: {} "
                  "attempts in {:.1f} s (policy allows <= {}), waits announced {} s, "
                  "server-side gaps between refusals {} s ({}/{} >= the wait before them, "
                  "training included); SIGTERM mid-wait: exit status {} after {:.2f} s",
                  kInitialS, attempts, ran_s, allowed, delays, gaps, waited, pairs,
                  exit.ok() && WIFEXITED(*exit) ? WEXITSTATUS(*exit) : -1, stop_s));
}

}  // namespace fedec::reliability
