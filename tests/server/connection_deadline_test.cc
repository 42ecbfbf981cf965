// The event loop's per-connection deadlines on made-up times.
#include "server/connection_deadline.h"

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

DeadlineTimeouts Timeouts() { return {seconds(2), seconds(30)}; }

TEST(ConnectionDeadline, UnauthenticatedConnectionIsDueAtTheHandshakeDeadlineWhateverItSends) {
  DeadlineInputs in;
  in.accepted_at = seconds(100);
  in.last_read_at = seconds(101);  // A byte a second does not extend it (slowloris).
  std::optional<Deadline> d = NextDeadline(in, Timeouts());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->at, seconds(102));
  EXPECT_EQ(d->kind, DeadlineKind::kHandshake);
}

TEST(ConnectionDeadline, ReadyConnectionIsDueOneIoTimeoutAfterItsLastByte) {
  DeadlineInputs in;
  in.authenticated = true;
  in.accepted_at = seconds(1);
  in.last_read_at = seconds(50);
  std::optional<Deadline> d = NextDeadline(in, Timeouts());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->at, seconds(80));
  EXPECT_EQ(d->kind, DeadlineKind::kReadIdle);
}

TEST(ConnectionDeadline, UnwrittenOutputIsDueOneIoTimeoutAfterTheLastProgress) {
  DeadlineInputs in;
  in.authenticated = true;
  in.waiting_for_model = true;
  in.has_output = true;
  in.last_read_at = seconds(10);
  in.last_write_at = seconds(20);
  in.next_heartbeat_at = seconds(21);
  std::optional<Deadline> d = NextDeadline(in, Timeouts());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->at, seconds(50));
  EXPECT_EQ(d->kind, DeadlineKind::kWriteStall) << "no heartbeat piles onto unwritten output";
}

TEST(ConnectionDeadline, WaitingRobotIsDueAtItsNextHeartbeatNotAtAReadTimeout) {
  DeadlineInputs in;
  in.authenticated = true;
  in.waiting_for_model = true;
  in.last_read_at = seconds(10);  // Silent for longer than io: it is waiting, not gone.
  in.next_heartbeat_at = seconds(45);
  std::optional<Deadline> d = NextDeadline(in, Timeouts());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->at, seconds(45));
  EXPECT_EQ(d->kind, DeadlineKind::kHeartbeat);
}

TEST(ConnectionDeadline, BusyConnectionHasNoDeadline) {
  DeadlineInputs in;
  in.busy = true;
  EXPECT_FALSE(NextDeadline(in, Timeouts()));
}

TEST(ConnectionDeadline, UnauthenticatedPeerThatReadsNothingIsDueAtTheEarlierOfTheTwo) {
  DeadlineInputs in;
  in.accepted_at = seconds(0);
  in.has_output = true;
  in.last_write_at = milliseconds(500);
  DeadlineTimeouts t{seconds(2), milliseconds(800)};
  std::optional<Deadline> d = NextDeadline(in, t);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->at, milliseconds(1300));
}

}  // namespace
}  // namespace fedec::server
