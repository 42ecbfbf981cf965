// The reliability suites (RELIABILITY.md sections A-F), each a function that runs its
// cases against live fedec-server processes, records pass criteria as Report checks and
// its measurements as figures. Every case is bounded in count and time; the long mode
// only raises the counts.
//
// Thread-safety: run one suite at a time from the runner's main thread.
#ifndef FEDEC_TESTS_RELIABILITY_SUITES_H_
#define FEDEC_TESTS_RELIABILITY_SUITES_H_

#include <cstdint>
#include <string>

#include "tests/reliability/report.h"
#include "tests/support/live_server.h"

namespace fedec::reliability {

// The live fedec-server harness is the shared test-support library's.
using testing::LiveServer;
using testing::ServerSetup;

struct RunOptions {
  bool long_mode = false;
  uint64_t seed = 1;
  std::string self_binary;  // This runner, re-executed as the upload child (C1).
  // Fast-mode count, or the long-mode one.
  int Count(int fast, int slow) const { return long_mode ? slow : fast; }
};

void RunBadInputSuite(const RunOptions& options, Report& report);    // A
void RunLiveFuzzSuite(const RunOptions& options, Report& report);    // B3, B2 in-process
void RunFaultSuite(const RunOptions& options, Report& report);       // C1, C4-C6
void RunSoakSuite(const RunOptions& options, Report& report);        // C9
void RunCrashPointSuite(const RunOptions& options, Report& report);  // C2, C8, E4
void RunSecuritySuite(const RunOptions& options, Report& report);    // D1-D5, D7
void RunPoisoningSuite(const RunOptions& options, Report& report);   // D6, robust rules
// Part of P: the server's `aggregation` rules on a clean and a poisoned live round.
void MeasureServerAggregationRules(const RunOptions& options, Report& report);
void RunNetworkSuite(const RunOptions& options, Report& report);     // F
void RunPacketLossSuite(const RunOptions& options, Report& report);  // F3 (netns + nft)
void RunLatencySuite(const RunOptions& options, Report& report);     // F3 RTT (+ loss)
void RunSystemdSuite(const RunOptions& options, Report& report);     // E1, E2
void RunWatchdogSuite(const RunOptions& options, Report& report);    // E3 (fake NOTIFY_SOCKET)
void RunOutageSuite(const RunOptions& options, Report& report);      // C7 (long)
void RunFdLimitSuite(const RunOptions& options, Report& report);     // A10 at RLIMIT_NOFILE
// A real fedec-robot's refusal backoff against a server that refuses its updates.
void RunRefusalSuite(const RunOptions& options, Report& report);

// The upload child of C1: uploads one blob as a robot and prints each ACK; main() runs
// it when the runner is started as `fedec_reliability upload-child ...`.
int RunUploadChild(int argc, char** argv);

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_SUITES_H_
