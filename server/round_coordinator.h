// RoundCoordinator: decides when Fed-EC rounds open and close (paper Algorithm 1, with
// the deadline and quorum of a real fleet). Pure policy over a Clock: no sockets, no
// disk; the daemon feeds it accepted uploads and polls it.
//
// Rules:
// - Rounds are numbered from 1. Round r accepts uploads tagged r only: an upload for an
//   older round is STALE (a straggler or a replay), one for a newer round is FUTURE (the
//   robot is confused); a second upload of the same robot in the same round is a
//   DUPLICATE (the robot lost our ACK) and is answered as the first, never counted twice.
// - A round closes as soon as every expected robot has uploaded (kAllIn).
// - Its deadline runs from the first accepted upload, not from the opening, so that a
//   fleet that is offline (or still training) does not burn through empty rounds. At the
//   deadline a round with at least `min_robots` uploads closes for aggregation
//   (kDeadlineQuorum); one with fewer is skipped (kDeadlineSkipped): nothing is
//   aggregated, the robots that uploaded keep their own models, and the next round
//   opens. Either way a straggler can never hang the server.
// - Restarting on recovered state: construct with the open round and the robots whose
//   uploads for it were durably committed; the deadline restarts from the construction
//   time (the old deadline died with the old process).
//
// Thread-safety: not thread-safe; the daemon calls it from its main loop only.
#ifndef FEDEC_SERVER_ROUND_COORDINATOR_H_
#define FEDEC_SERVER_ROUND_COORDINATOR_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/clock.h"

namespace fedec::server {

struct RoundPolicy {
  int expected_robots = 9;
  int min_robots = 2;
  std::chrono::nanoseconds deadline = std::chrono::seconds(600);
};

enum class UploadVerdict { kAccepted, kDuplicate, kStaleRound, kFutureRound };
std::string_view UploadVerdictName(UploadVerdict verdict);

enum class CloseReason { kAllIn, kDeadlineQuorum, kDeadlineSkipped };
std::string_view CloseReasonName(CloseReason reason);

struct RoundClose {
  int64_t round = 0;
  CloseReason reason = CloseReason::kAllIn;
  std::vector<std::string> robots;  // Who uploaded, sorted.
  bool aggregate() const { return reason != CloseReason::kDeadlineSkipped; }
};

class RoundCoordinator {
 public:
  // REQUIRES: 1 <= policy.min_robots <= policy.expected_robots, deadline > 0,
  // open_round >= 1. `clock` must outlive the coordinator.
  RoundCoordinator(const RoundPolicy& policy, base::Clock* clock, int64_t open_round = 1,
                   const std::vector<std::string>& recovered_uploads = {});

  int64_t open_round() const { return round_; }
  int uploads() const { return static_cast<int>(uploaded_.size()); }
  bool HasUploaded(const std::string& robot) const { return uploaded_.count(robot) > 0; }

  // What to do with an upload from `robot` tagged `round`. Only kAccepted changes state.
  UploadVerdict Classify(const std::string& robot, int64_t round) const;
  // Classifies and, when accepted, records the upload (it must already be durable).
  UploadVerdict OnUpload(const std::string& robot, int64_t round);

  // The close decision if the round should close now; nullopt while it stays open.
  std::optional<RoundClose> Poll() const;
  // Time until the deadline fires (zero if past), or nullopt while no deadline runs.
  std::optional<std::chrono::nanoseconds> TimeToDeadline() const;

  // Closes the open round (after its result is durable) and opens the next one. The
  // caller decides when: normally when Poll() says so, or on recovery of a round that
  // had already closed before a restart.
  void AdvanceToNextRound();

 private:
  RoundPolicy policy_;
  base::Clock* clock_;
  int64_t round_;
  std::set<std::string> uploaded_;
  std::optional<std::chrono::nanoseconds> deadline_at_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_ROUND_COORDINATOR_H_
