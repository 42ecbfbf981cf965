#include "tests/support/daemon_process.h"

#include <signal.h>
#include <sys/wait.h>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::testing {
namespace {

using ::testing::HasSubstr;
using std::chrono::milliseconds;

class DaemonProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<std::string> dir = MakeTempDir("fedec_daemon_process_test");
    ASSERT_TRUE(dir.ok()) << dir.status();
    dir_ = *dir;
  }
  void TearDown() override { RemoveTree(dir_); }
  StatusOr<DaemonProcess> Shell(const std::string& script) {
    return DaemonProcess::Start("sh", "/bin/sh", {"-c", script}, dir_);
  }
  std::string dir_;
};

TEST_F(DaemonProcessTest, WaitsForTheReadyNotification) {
  StatusOr<DaemonProcess> p =
      Shell("systemd-notify --no-block --ready --status=serving; exec sleep 60");
  ASSERT_TRUE(p.ok()) << p.status();
  StatusOr<std::string> ready = p->WaitForNotify("READY=1", milliseconds(10000));
  ASSERT_TRUE(ready.ok()) << ready.status();
  EXPECT_THAT(*ready, HasSubstr("STATUS=serving"));
  EXPECT_TRUE(p->running());
  p->Signal(SIGKILL);
  StatusOr<int> status = p->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(status.ok());
  EXPECT_TRUE(WIFSIGNALED(*status));
  EXPECT_EQ(WTERMSIG(*status), SIGKILL);
}

TEST_F(DaemonProcessTest, EarlyExitIsReportedWithTheLog) {
  StatusOr<DaemonProcess> p = Shell("echo 'bad config' >&2; exit 3");
  ASSERT_TRUE(p.ok());
  StatusOr<std::string> ready = p->WaitForNotify("READY=1", milliseconds(10000));
  ASSERT_FALSE(ready.ok());
  EXPECT_EQ(ready.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(ready.status().message()), HasSubstr("exit code 3"));
  EXPECT_THAT(std::string(ready.status().message()), HasSubstr("bad config"));
}

TEST_F(DaemonProcessTest, WaitingIsBounded) {
  StatusOr<DaemonProcess> p = Shell("exec sleep 60");
  ASSERT_TRUE(p.ok());
  StatusOr<std::string> ready = p->WaitForNotify("READY=1", milliseconds(200));
  EXPECT_EQ(ready.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(p->WaitForExit(milliseconds(100)).status().code(),
            StatusCode::kDeadlineExceeded);
}  // The destructor kills the sleeping shell.

TEST_F(DaemonProcessTest, AMissingBinaryIsAnErrorAtStartNamingIt) {
  StatusOr<DaemonProcess> p = DaemonProcess::Start("ghost", dir_ + "/fedec-ghost", {}, dir_);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(std::string(p.status().message()), HasSubstr("fedec-ghost"));
}

TEST(PickFreeLoopbackPort, ReturnsAUsablePort) {
  StatusOr<uint16_t> port = PickFreeLoopbackPort();
  ASSERT_TRUE(port.ok()) << port.status();
  EXPECT_GT(*port, 0);
}

}  // namespace
}  // namespace fedec::testing
