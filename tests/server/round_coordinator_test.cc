#include "server/round_coordinator.h"

#include <chrono>

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using std::chrono::seconds;

class RoundCoordinatorTest : public ::testing::Test {
 protected:
  RoundPolicy Policy(int expected, int quorum, int deadline_s) {
    return RoundPolicy{expected, quorum, seconds(deadline_s)};
  }
  base::FakeClock clock_;
};

TEST_F(RoundCoordinatorTest, ClosesAsSoonAsEveryExpectedRobotUploaded) {
  RoundCoordinator rc(Policy(3, 2, 60), &clock_);
  EXPECT_EQ(rc.OnUpload("a", 1), UploadVerdict::kAccepted);
  EXPECT_EQ(rc.OnUpload("b", 1), UploadVerdict::kAccepted);
  EXPECT_FALSE(rc.Poll().has_value());
  EXPECT_EQ(rc.OnUpload("c", 1), UploadVerdict::kAccepted);
  std::optional<RoundClose> close = rc.Poll();
  ASSERT_TRUE(close.has_value());
  EXPECT_EQ(close->reason, CloseReason::kAllIn);
  EXPECT_EQ(close->round, 1);
  EXPECT_EQ(close->robots, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(close->aggregate());
}

TEST_F(RoundCoordinatorTest, DeadlineRunsFromTheFirstUploadNotTheOpening) {
  RoundCoordinator rc(Policy(3, 1, 60), &clock_);
  clock_.Advance(seconds(3600));  // The fleet is offline: nothing closes.
  EXPECT_FALSE(rc.Poll().has_value());
  EXPECT_FALSE(rc.TimeToDeadline().has_value());
  rc.OnUpload("a", 1);
  EXPECT_EQ(*rc.TimeToDeadline(), seconds(60));
  clock_.Advance(seconds(59));
  EXPECT_FALSE(rc.Poll().has_value());
  clock_.Advance(seconds(1));
  ASSERT_TRUE(rc.Poll().has_value());
  EXPECT_EQ(rc.Poll()->reason, CloseReason::kDeadlineQuorum);
  EXPECT_EQ(*rc.TimeToDeadline(), seconds(0));
}

TEST_F(RoundCoordinatorTest, DeadlineBelowQuorumSkipsTheRound) {
  RoundCoordinator rc(Policy(5, 3, 10), &clock_);
  rc.OnUpload("a", 1);
  rc.OnUpload("b", 1);
  clock_.Advance(seconds(10));
  std::optional<RoundClose> close = rc.Poll();
  ASSERT_TRUE(close.has_value());
  EXPECT_EQ(close->reason, CloseReason::kDeadlineSkipped);
  EXPECT_FALSE(close->aggregate());
  rc.AdvanceToNextRound();
  EXPECT_EQ(rc.open_round(), 2);
  EXPECT_EQ(rc.uploads(), 0);
}

TEST_F(RoundCoordinatorTest, DuplicateUploadIsNotCountedTwice) {
  RoundCoordinator rc(Policy(2, 1, 10), &clock_);
  EXPECT_EQ(rc.OnUpload("a", 1), UploadVerdict::kAccepted);
  EXPECT_EQ(rc.OnUpload("a", 1), UploadVerdict::kDuplicate);
  EXPECT_EQ(rc.uploads(), 1);
  EXPECT_FALSE(rc.Poll().has_value());
}

TEST_F(RoundCoordinatorTest, StaleAndFutureRoundsAreRefused) {
  RoundCoordinator rc(Policy(1, 1, 10), &clock_);
  rc.OnUpload("a", 1);
  rc.AdvanceToNextRound();
  EXPECT_EQ(rc.OnUpload("late", 1), UploadVerdict::kStaleRound);
  EXPECT_EQ(rc.OnUpload("eager", 3), UploadVerdict::kFutureRound);
  EXPECT_EQ(rc.uploads(), 0) << "refused uploads never count";
  EXPECT_EQ(rc.Classify("a", 2), UploadVerdict::kAccepted);
}

TEST_F(RoundCoordinatorTest, StragglerArrivingAfterTheCloseIsStale) {
  RoundCoordinator rc(Policy(3, 2, 30), &clock_);
  rc.OnUpload("a", 1);
  rc.OnUpload("b", 1);
  clock_.Advance(seconds(30));
  ASSERT_TRUE(rc.Poll().has_value());
  rc.AdvanceToNextRound();
  EXPECT_EQ(rc.OnUpload("slow", 1), UploadVerdict::kStaleRound);
  EXPECT_FALSE(rc.HasUploaded("slow"));
}

TEST_F(RoundCoordinatorTest, RecoveredUploadsCountAndRestartTheDeadline) {
  RoundCoordinator rc(Policy(3, 2, 20), &clock_, /*open_round=*/7, {"b", "a"});
  EXPECT_EQ(rc.open_round(), 7);
  EXPECT_EQ(rc.uploads(), 2);
  EXPECT_EQ(rc.OnUpload("a", 7), UploadVerdict::kDuplicate);
  EXPECT_EQ(*rc.TimeToDeadline(), seconds(20));
  clock_.Advance(seconds(20));
  ASSERT_TRUE(rc.Poll().has_value());
  EXPECT_EQ(rc.Poll()->reason, CloseReason::kDeadlineQuorum);
}

TEST_F(RoundCoordinatorTest, ANewRoundHasNoDeadlineUntilItsFirstUpload) {
  RoundCoordinator rc(Policy(1, 1, 5), &clock_);
  rc.OnUpload("a", 1);
  rc.AdvanceToNextRound();
  EXPECT_FALSE(rc.TimeToDeadline().has_value());
  clock_.Advance(seconds(100));
  EXPECT_FALSE(rc.Poll().has_value());
}

TEST_F(RoundCoordinatorTest, VerdictAndReasonNamesAreStable) {
  EXPECT_EQ(UploadVerdictName(UploadVerdict::kStaleRound), "stale_round");
  EXPECT_EQ(CloseReasonName(CloseReason::kDeadlineSkipped), "deadline_skipped");
}

TEST(RoundCoordinatorDeathTest, QuorumAboveTheFleetIsABug) {
  base::FakeClock clock;
  EXPECT_DEATH(RoundCoordinator(RoundPolicy{2, 3, seconds(5)}, &clock), "min_robots");
}

}  // namespace
}  // namespace fedec::server
