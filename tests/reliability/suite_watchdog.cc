// RELIABILITY.md E3 through the fake NOTIFY_SOCKET that DaemonProcess gives the server,
// with WATCHDOG_USEC set as systemd sets it:
//   - READY=1 only once the port accepts and recovery is done: a server is SIGKILLed
//     after an upload was committed, restarted, and the first status request after READY
//     (one attempt, no retry) must be answered and already count that upload;
//   - WATCHDOG=1 gaps <= WATCHDOG_USEC / 2 while robots upload;
//   - the accept loop wedged on purpose (test_wedge_file, server_daemon.h): no ping
//     between the hook's "wedged" and "resumed" STATUS lines, the last ping within one
//     interval of the wedge's start, pings back after it.
// Orderings and counts are checked in every mode; the time bounds (the gap and "within
// one interval") only in the long mode, since CI under load runs at half speed. Times are
// when this runner read each message, within about 40 ms of its arrival.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <thread>

#include "common/base/stats.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

constexpr int64_t kWatchdogUsec = 2'000'000;  // Pings every 500 ms or so, gaps <= 1 s.

struct Stamped {
  double at_s;  // Since the recorder started.
  std::string text;
};

// Reads the server's notify messages as they come, stamping each with its arrival.
class NotifyRecorder {
 public:
  explicit NotifyRecorder(LiveServer& s)
      : server_(s), seen_(s.Notifications(milliseconds(0)).size()), start_(SteadyClock::now()) {}
  // Collects for `duration` (in 20 ms waits), or until `stop` is true.
  void Record(milliseconds duration, const std::atomic<bool>* stop = nullptr) {
    const auto end = SteadyClock::now() + duration;
    while (SteadyClock::now() < end && !(stop != nullptr && stop->load())) {
      const std::vector<std::string>& all = server_.Notifications(milliseconds(20));
      for (; seen_ < all.size(); ++seen_) messages_.push_back({Now(), all[seen_]});
    }
  }
  double Now() const { return std::chrono::duration<double>(SteadyClock::now() - start_).count(); }
  const std::vector<Stamped>& messages() const { return messages_; }
  // Arrival times of the messages containing `needle` in [from_s, to_s).
  std::vector<double> Times(const std::string& needle, double from_s = 0, double to_s = 1e9) const {
    std::vector<double> t;
    for (const Stamped& m : messages_) {
      if (m.text.find(needle) != std::string::npos && m.at_s >= from_s && m.at_s < to_s) {
        t.push_back(m.at_s);
      }
    }
    return t;
  }

 private:
  LiveServer& server_;
  size_t seen_;
  SteadyClock::time_point start_;
  std::vector<Stamped> messages_;
};

std::vector<double> Gaps(const std::vector<double>& times) {
  std::vector<double> gaps;
  for (size_t i = 1; i < times.size(); ++i) gaps.push_back(times[i] - times[i - 1]);
  return gaps;
}

// READY after recovery: the upload committed before a SIGKILL is counted by the first
// status answer after READY=1.
bool ReadyAfterRecovery(LiveServer& s, const std::vector<std::string>& env,
                        const std::vector<std::string>& args, Report& report) {
  if (!report.Check(s.Start().ok(), "E3: first start")) return false;
  UploadOutcome up = UploadAs(s, 1, 1, ValidBlob(91), 64 * 1024);
  report.Check(up.status.ok(), "E3: an upload commits before the kill: " + up.status.ToString());
  s.Kill();
  if (!report.Check(s.Start(env, args).ok(), "E3: restart with WATCHDOG_USEC after SIGKILL")) {
    return false;
  }
  StatusOr<nlohmann::json> st = s.StatusJson();  // Right after READY=1, once.
  report.Check(st.ok() && (*st)["uploads_in_round"] == 1,
               fmt::format("E3: the first status request after READY=1 is answered and counts "
                           "the upload committed before the SIGKILL: {}",
                           st.ok() ? (*st)["uploads_in_round"].dump() : st.status().ToString()));
  return true;
}

}  // namespace

void RunWatchdogSuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 12;
  auto server = LiveServer::Create("watchdog", setup);
  if (!report.Check(server.ok(), "E3: create")) return;
  LiveServer& s = **server;
  const std::string wedge_file = s.dir() + "/wedge";
  const std::vector<std::string> env = {fmt::format("WATCHDOG_USEC={}", kWatchdogUsec)};
  if (!ReadyAfterRecovery(s, env, {"--test-wedge-file", wedge_file}, report)) return;
  NotifyRecorder recorder(s);

  // Serving: robots upload (throttled, so the connections last) while pings are timed.
  const int uploads = options.Count(4, 10);
  std::atomic<bool> uploads_done{false};
  std::thread robots([&] {
    for (int r = 2; r < 2 + uploads; ++r) (void)UploadAs(s, r, 1, ValidBlob(91), 64 * 1024, 24e6);
    uploads_done = true;
  });
  recorder.Record(milliseconds(60000), &uploads_done);
  robots.join();
  const std::vector<double> serving_gaps = Gaps(recorder.Times("WATCHDOG=1"));

  // Wedged: the hook stops the accept loop until the file is removed.
  std::ofstream(wedge_file) << "wedge\n";
  const double wedge_s = recorder.Now();
  recorder.Record(milliseconds(options.Count(3000, 6000)));
  ::unlink(wedge_file.c_str());
  const double unwedge_s = recorder.Now();
  recorder.Record(milliseconds(2000));

  const std::vector<double> wedged = recorder.Times("main loop wedged");
  const std::vector<double> resumed = recorder.Times("main loop resumed");
  const bool marked = wedged.size() == 1 && resumed.size() == 1;
  const size_t pings_while_wedged =
      marked ? recorder.Times("WATCHDOG=1", wedged[0], resumed[0]).size() : 0;
  const std::vector<double> before = recorder.Times("WATCHDOG=1", 0, unwedge_s);
  // Negative when the last ping came before the file was made.
  const double last_ping_after_wedge_s = before.empty() ? -1e9 : before.back() - wedge_s;
  const size_t pings_after = recorder.Times("WATCHDOG=1", unwedge_s).size();
  const double interval_s = kWatchdogUsec / 1e6;
  report.Check(
      serving_gaps.size() >= 2,
      fmt::format("E3: WATCHDOG=1 pings arrive while serving ({} gaps)", serving_gaps.size()));
  report.Check(marked && pings_while_wedged == 0 && pings_after >= 1,
               fmt::format("E3: no WATCHDOG=1 while the accept loop is wedged ({} seen; hook "
                           "marks {}/{}), {} after it resumes",
                           pings_while_wedged, wedged.size(), resumed.size(), pings_after));
  const double worst_gap = base::Quantile(serving_gaps, 1.0);
  if (options.long_mode) {
    report.Check(worst_gap <= interval_s / 2,
                 fmt::format("E3: worst WATCHDOG=1 gap {:.3f} s <= WATCHDOG_USEC/2 = {:.3f} s",
                             worst_gap, interval_s / 2));
    report.Check(last_ping_after_wedge_s <= interval_s,
                 fmt::format("E3: the last ping {:+.3f} s from the wedge's start <= one interval",
                             last_ping_after_wedge_s));
  }
  report.Check(s.Stop().ok(), "E3: SIGTERM after the wedge");
  report.Figure(
      "Watchdog",
      fmt::format(
          "fake NOTIFY_SOCKET, WATCHDOG_USEC {:.1f} s: READY=1 after a SIGKILL answered "
          "the first status request, the committed upload already counted; while {} "
          "robots uploaded one after the other, {} WATCHDOG=1 gaps p50/max {:.3f}/{:.3f} s (bound "
          "{:.3f} s); "
          "accept loop wedged (--test-wedge-file) for {:.1f} s: last ping {:+.3f} s from "
          "the wedge's start (bound +{:.1f} s), {} pings while wedged, {} in the 2 s after it",
          interval_s, uploads, serving_gaps.size(), base::Quantile(serving_gaps, 0.5), worst_gap,
          interval_s / 2, unwedge_s - wedge_s, last_ping_after_wedge_s, interval_s,
          pings_while_wedged, pings_after));
}

}  // namespace fedec::reliability
