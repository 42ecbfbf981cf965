// fedec_reliability: runs the RELIABILITY.md suites against live fedec-server processes
// and prints the "Figures to report" table. Exits 1 when any pass criterion failed.
//
//   fedec_reliability [--long] [--only A,B,C,K,D,P,S,F,L,R,E,N,Q,O,M] [--json PATH] [--seed N]
//
// The fast mode (default) is what ctest runs; --long raises every count to the
// RELIABILITY.md figures (see docs/reliability.md for the command and its runtime).
#include <signal.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "tests/reliability/report.h"
#include "tests/reliability/suites.h"

namespace {

void Usage() {
  std::fprintf(stderr,
               "usage: fedec_reliability [--long] [--only A,B,C,K,D,P,S,F,L,R,E,N,Q,O,M] [--json PATH] "
               "[--seed N]\n"
               "  A bad input, B live structured fuzz, C robot/network faults, K server crash\n"
               "  points and disk faults, D authentication, P poisoning, S soak, F network,\n"
               "  L packet loss (netns + nft, root), R latency 100 ms RTT (+ 1 %% loss as root),\n"
               "  E systemd units, N readiness and watchdog (fake NOTIFY_SOCKET),\n"
               "  Q a real robot's refusal backoff, O server outage (long), M descriptor limit\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fedec::reliability;
  if (argc > 1 && std::strcmp(argv[1], "upload-child") == 0) return RunUploadChild(argc, argv);
  ::signal(SIGPIPE, SIG_IGN);
  RunOptions options;
  options.self_binary = "/proc/self/exe";
  std::string only = "ABCKDPSFLRENQOM", json_path;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--long") {
      options.long_mode = true;
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      options.seed = std::stoull(argv[++i]);
    } else {
      Usage();
      return a == "--help" ? 0 : 2;
    }
  }
  char self[4096];
  ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n > 0) options.self_binary.assign(self, static_cast<size_t>(n));
  const auto start = std::chrono::steady_clock::now();
  Report report;
  struct Suite {
    char letter;
    void (*run)(const RunOptions&, Report&);
  };
  const Suite suites[] = {{'A', RunBadInputSuite}, {'K', RunCrashPointSuite},
                          {'D', RunSecuritySuite}, {'P', RunPoisoningSuite},
                          {'C', RunFaultSuite}, {'S', RunSoakSuite},
                          {'F', RunNetworkSuite}, {'L', RunPacketLossSuite},
                          {'R', RunLatencySuite},
                          {'B', RunLiveFuzzSuite},
                          {'E', RunSystemdSuite}, {'N', RunWatchdogSuite}, {'Q', RunRefusalSuite}, {'O', RunOutageSuite},
                          {'M', RunFdLimitSuite}};
  for (const Suite& s : suites) {
    if (only.find(s.letter) == std::string::npos) continue;
    const auto t0 = std::chrono::steady_clock::now();
    s.run(options, report);
    std::fprintf(stderr, "suite %c: %.1f s\n", s.letter,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fedec reliability, %s mode, %.1f s\n%s", options.long_mode ? "long" : "fast",
              wall_s, report.Summary().c_str());
  if (!json_path.empty()) {
    std::ofstream(json_path) << report.ToJson(options.long_mode ? "long" : "fast", wall_s);
  }
  return report.failures() == 0 ? 0 : 1;
}
