// ChildProcess with real programs (/bin/sh, sleep). Waits that must end are bounded
// generously (kLong) and never timed: a loaded machine only makes them slower.
#include "tests/support/child_process.h"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "common/base/check.h"
#include "common/base/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::testing {
namespace {

using std::chrono::milliseconds;
using ::testing::HasSubstr;

constexpr milliseconds kLong(60000);  // Far beyond what any of these children need.

StatusOr<ChildProcess> Shell(const std::string& script, ChildOptions options = {}) {
  options.argv = {"/bin/sh", "-c", script};
  return ChildProcess::Start(std::move(options));
}

// A fresh directory under /tmp, removed with what it holds.
struct TempDir {
  TempDir() {
    char name[] = "/tmp/fedec_child_process_test.XXXXXX";
    CHECK(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string path;
};

ChildOptions Captured() {
  ChildOptions options;
  options.stdout_to = ChildOutput::Capture();
  options.stderr_to = ChildOutput::Capture();
  return options;
}

TEST(ChildProcess, ReportsTheExitCodeAndNamesTheCommandWhenItIsNotZero) {
  StatusOr<ChildProcess> child = Shell("exit 3");
  ASSERT_TRUE(child.ok()) << child.status();
  StatusOr<ExitStatus> status = child->Wait(kLong);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_TRUE(status->exited());
  EXPECT_EQ(status->exit_code(), 3);
  EXPECT_FALSE(status->success());
  EXPECT_EQ(status->ShellCode(), 3);
  EXPECT_EQ(status->ToString(), "exit code 3");
  Status success = child->WaitForSuccess(kLong);
  EXPECT_EQ(success.code(), StatusCode::kAborted);
  EXPECT_THAT(std::string(success.message()), HasSubstr("/bin/sh -c 'exit 3'"));
  EXPECT_THAT(std::string(success.message()), HasSubstr("exit code 3"));
  EXPECT_FALSE(child->running());
}

TEST(ChildProcess, ZeroExitIsSuccess) {
  StatusOr<ChildProcess> child = Shell("exit 0");
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_TRUE(child->WaitForSuccess(kLong).ok());
  ASSERT_TRUE(child->exit_status().has_value());
  EXPECT_TRUE(child->exit_status()->success());
}

TEST(ChildProcess, ReportsTheSignalThatKilledIt) {
  StatusOr<ChildProcess> child = Shell("exec sleep 60");
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_TRUE(child->running());
  ASSERT_TRUE(child->Signal(SIGTERM).ok());
  StatusOr<ExitStatus> status = child->Wait(kLong);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_TRUE(status->signaled());
  EXPECT_EQ(status->term_signal(), SIGTERM);
  EXPECT_EQ(status->ShellCode(), 128 + SIGTERM);
  EXPECT_THAT(status->ToString(), HasSubstr("killed by signal 15"));
  Status again = child->Signal(SIGTERM);
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition) << "its pid may be reused now";
  EXPECT_THAT(std::string(again.message()), HasSubstr("sleep 60"));
}

TEST(ChildProcess, WaitTimesOutWhileTheChildRunsAndNamesIt) {
  StatusOr<ChildProcess> child = Shell("exec sleep 60");
  ASSERT_TRUE(child.ok()) << child.status();
  StatusOr<ExitStatus> status = child->Wait(milliseconds(50));
  EXPECT_EQ(status.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_THAT(std::string(status.status().message()), HasSubstr("sleep 60"));
  EXPECT_THAT(std::string(status.status().message()), HasSubstr("50 ms"));
  EXPECT_TRUE(child->running()) << "a timed-out wait leaves the child alone";
  EXPECT_EQ(child->Wait(milliseconds(0)).status().code(), StatusCode::kDeadlineExceeded);
}

TEST(ChildProcess, StopEscalatesToSigkillWhenSigtermIsIgnored) {
  // An ignored signal stays ignored across exec, so sleep itself ignores SIGTERM.
  StatusOr<ChildProcess> child = Shell("trap '' TERM; echo ignoring; exec sleep 60", Captured());
  ASSERT_TRUE(child.ok()) << child.status();
  // Waits read the captured output; the shell ignores SIGTERM once it has said so.
  for (int i = 0; i < 6000 && child->captured_stdout().empty(); ++i) {
    ASSERT_FALSE(child->Wait(milliseconds(10)).ok()) << "it ended before ignoring SIGTERM";
  }
  ASSERT_EQ(child->captured_stdout(), "ignoring\n");
  ExitStatus status = child->Stop(milliseconds(100));
  EXPECT_EQ(status.term_signal(), SIGKILL) << status.ToString();
  EXPECT_FALSE(child->running());
}

TEST(ChildProcess, StopOfAChildThatHonoursSigtermEndsIt) {
  StatusOr<ChildProcess> child = Shell("exec sleep 60");
  ASSERT_TRUE(child.ok()) << child.status();
  EXPECT_EQ(child->Stop(kLong).term_signal(), SIGTERM);
  EXPECT_EQ(child->Stop(kLong).term_signal(), SIGTERM) << "stopping again is harmless";
}

TEST(ChildProcess, AMissingProgramIsNotFoundNamingIt) {
  ChildOptions options;
  options.argv = {"/nonexistent/fedec-nothing", "--flag"};
  StatusOr<ChildProcess> child = ChildProcess::Start(options);
  ASSERT_FALSE(child.ok());
  EXPECT_EQ(child.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(std::string(child.status().message()),
              HasSubstr("starting /nonexistent/fedec-nothing --flag: execve"));
}

TEST(ChildProcess, AFileThatIsNotExecutableIsPermissionDenied) {
  TempDir dir;
  const std::string script = dir.path + "/script.sh";
  ASSERT_TRUE(base::WriteFileAtomically(script, "#!/bin/sh\nexit 0\n").ok());  // Mode 0644.
  ChildOptions options;
  options.argv = {script};
  StatusOr<ChildProcess> child = ChildProcess::Start(options);
  ASSERT_FALSE(child.ok());
  EXPECT_EQ(child.status().code(), StatusCode::kPermissionDenied) << child.status();
  EXPECT_THAT(std::string(child.status().message()), HasSubstr(script));
}

TEST(ChildProcess, AnUnwritableOutputFileIsAnErrorNamingIt) {
  ChildOptions options;
  options.argv = {"/bin/true"};
  options.stdout_to = ChildOutput::AppendToFile("/nonexistent/dir/out.log");
  StatusOr<ChildProcess> child = ChildProcess::Start(options);
  ASSERT_FALSE(child.ok());
  EXPECT_THAT(std::string(child.status().message()), HasSubstr("/nonexistent/dir/out.log"));
  EXPECT_THAT(std::string(child.status().message()), HasSubstr("starting /bin/true"));
}

TEST(ChildProcess, CapturesStdoutAndStderrApart) {
  StatusOr<ChildProcess> child = Shell("echo out; echo err >&2; echo more", Captured());
  ASSERT_TRUE(child.ok()) << child.status();
  ASSERT_TRUE(child->WaitForSuccess(kLong).ok());
  EXPECT_EQ(child->captured_stdout(), "out\nmore\n");
  EXPECT_EQ(child->captured_stderr(), "err\n");
}

TEST(ChildProcess, CapturesMoreThanAPipeHoldsWithoutDeadlocking) {
  StatusOr<ChildProcess> child = Shell("head -c 300000 /dev/zero", Captured());
  ASSERT_TRUE(child.ok()) << child.status();
  ASSERT_TRUE(child->WaitForSuccess(kLong).ok());
  EXPECT_EQ(child->captured_stdout().size(), 300000u);
}

TEST(ChildProcess, AppendsBothStreamsToOneFile) {
  TempDir dir;
  const std::string log = dir.path + "/child.log";
  ASSERT_TRUE(base::WriteFileAtomically(log, "earlier\n").ok());
  ChildOptions options;
  options.stdout_to = ChildOutput::AppendToFile(log);
  options.stderr_to = ChildOutput::LikeStdout();
  StatusOr<ChildProcess> child = Shell("echo out; echo err >&2", options);
  ASSERT_TRUE(child.ok()) << child.status();
  ASSERT_TRUE(child->WaitForSuccess(kLong).ok());
  EXPECT_EQ(*base::ReadFile(log), "earlier\nout\nerr\n");
}

TEST(ChildProcess, EnvironmentEntriesAreAddedAndReplaceTheParentsOfTheSameKey) {
  ::setenv("FEDEC_CHILD_TEST_A", "parent", 1);
  ::setenv("FEDEC_CHILD_TEST_B", "kept", 1);
  ChildOptions options = Captured();
  options.env = {"FEDEC_CHILD_TEST_A=child", "FEDEC_CHILD_TEST_C=new"};
  StatusOr<ChildProcess> child = Shell(
      "echo $FEDEC_CHILD_TEST_A $FEDEC_CHILD_TEST_B $FEDEC_CHILD_TEST_C;"
      "env | grep -c '^FEDEC_CHILD_TEST_A='",
      options);
  ::unsetenv("FEDEC_CHILD_TEST_A");
  ::unsetenv("FEDEC_CHILD_TEST_B");
  ASSERT_TRUE(child.ok()) << child.status();
  ASSERT_TRUE(child->WaitForSuccess(kLong).ok());
  EXPECT_EQ(child->captured_stdout(), "child kept new\n1\n");
}

TEST(ChildProcess, DroppingARunningChildKillsAndReapsIt) {
  pid_t pid = -1;
  {
    StatusOr<ChildProcess> child = Shell("exec sleep 60");
    ASSERT_TRUE(child.ok()) << child.status();
    pid = child->pid();
    ASSERT_EQ(::kill(pid, 0), 0);
  }
  EXPECT_NE(::kill(pid, 0), 0) << "no process (not even a zombie) is left";
  EXPECT_EQ(errno, ESRCH);
}

TEST(ChildProcess, TheDeathSignalArrivesWhenTheStartingThreadExits) {
  std::optional<ChildProcess> child;
  std::thread starter([&] {
    ChildOptions options;
    options.argv = {"/bin/sh", "-c", "exec sleep 60"};
    options.death_signal = SIGUSR1;
    StatusOr<ChildProcess> started = ChildProcess::Start(options);
    ASSERT_TRUE(started.ok()) << started.status();
    child.emplace(std::move(*started));
  });
  starter.join();  // PR_SET_PDEATHSIG fires as this thread exits.
  ASSERT_TRUE(child.has_value());
  StatusOr<ExitStatus> status = child->Wait(kLong);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(status->term_signal(), SIGUSR1) << status->ToString();
}

TEST(ChildProcess, AMovedChildIsOwnedByItsNewHolder) {
  StatusOr<ChildProcess> child = Shell("exit 7");
  ASSERT_TRUE(child.ok()) << child.status();
  ChildProcess moved = std::move(*child);
  StatusOr<ExitStatus> status = moved.Wait(kLong);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(status->exit_code(), 7);
}

TEST(FindSiblingBinary, FindsAnExecutableBesideTheRunningBinary) {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  ASSERT_GT(n, 0);
  const std::string path(self, static_cast<size_t>(n));
  const std::string name = path.substr(path.rfind('/') + 1);
  StatusOr<std::string> found = FindSiblingBinary(name, "nowhere");
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(*found, path);
}

TEST(FindSiblingBinary, AMissingBinaryIsNotFoundNamingWhereItLooked) {
  StatusOr<std::string> found = FindSiblingBinary("fedec-no-such-binary", "server");
  ASSERT_FALSE(found.ok());
  EXPECT_EQ(found.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(std::string(found.status().message()), HasSubstr("fedec-no-such-binary"));
  EXPECT_THAT(std::string(found.status().message()), HasSubstr("server/fedec-no-such-binary"));
}

}  // namespace
}  // namespace fedec::testing
