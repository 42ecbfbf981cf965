#include "server/round_coordinator.h"

#include "common/base/check.h"

namespace fedec::server {

std::string_view UploadVerdictName(UploadVerdict verdict) {
  switch (verdict) {
    case UploadVerdict::kAccepted: return "accepted";
    case UploadVerdict::kDuplicate: return "duplicate";
    case UploadVerdict::kStaleRound: return "stale_round";
    case UploadVerdict::kFutureRound: return "future_round";
  }
  return "?";
}

std::string_view CloseReasonName(CloseReason reason) {
  switch (reason) {
    case CloseReason::kAllIn: return "all_in";
    case CloseReason::kDeadlineQuorum: return "deadline_quorum";
    case CloseReason::kDeadlineSkipped: return "deadline_skipped";
  }
  return "?";
}

RoundCoordinator::RoundCoordinator(const RoundPolicy& policy, base::Clock* clock,
                                   int64_t open_round,
                                   const std::vector<std::string>& recovered_uploads)
    : policy_(policy), clock_(clock), round_(open_round) {
  CHECK(clock_ != nullptr);
  CHECK_GE(policy_.min_robots, 1);
  CHECK_LE(policy_.min_robots, policy_.expected_robots);
  CHECK_GT(policy_.deadline.count(), 0);
  CHECK_GE(open_round, 1);
  uploaded_.insert(recovered_uploads.begin(), recovered_uploads.end());
  if (!uploaded_.empty()) deadline_at_ = clock_->Now() + policy_.deadline;
}

UploadVerdict RoundCoordinator::Classify(const std::string& robot, int64_t round) const {
  if (round < round_) return UploadVerdict::kStaleRound;
  if (round > round_) return UploadVerdict::kFutureRound;
  if (uploaded_.count(robot) > 0) return UploadVerdict::kDuplicate;
  return UploadVerdict::kAccepted;
}

UploadVerdict RoundCoordinator::OnUpload(const std::string& robot, int64_t round) {
  UploadVerdict verdict = Classify(robot, round);
  if (verdict != UploadVerdict::kAccepted) return verdict;
  uploaded_.insert(robot);
  if (!deadline_at_) deadline_at_ = clock_->Now() + policy_.deadline;
  return verdict;
}

std::optional<RoundClose> RoundCoordinator::Poll() const {
  RoundClose close;
  close.round = round_;
  close.robots.assign(uploaded_.begin(), uploaded_.end());
  if (uploads() >= policy_.expected_robots) {
    close.reason = CloseReason::kAllIn;
    return close;
  }
  if (!deadline_at_ || clock_->Now() < *deadline_at_) return std::nullopt;
  close.reason = uploads() >= policy_.min_robots ? CloseReason::kDeadlineQuorum
                                                 : CloseReason::kDeadlineSkipped;
  return close;
}

std::optional<std::chrono::nanoseconds> RoundCoordinator::TimeToDeadline() const {
  if (!deadline_at_) return std::nullopt;
  std::chrono::nanoseconds left = *deadline_at_ - clock_->Now();
  return left.count() > 0 ? left : std::chrono::nanoseconds(0);
}

void RoundCoordinator::AdvanceToNextRound() {
  ++round_;
  uploaded_.clear();
  deadline_at_.reset();
}

}  // namespace fedec::server
