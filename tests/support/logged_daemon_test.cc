#include "tests/support/logged_daemon.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "common/base/files.h"
#include "gtest/gtest.h"

namespace fedec::testing {
namespace {

std::string TempLog(const char* name) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            (std::string(name) + "-" + std::to_string(::getpid()) + ".log"))
                               .string();
  std::filesystem::remove(path);
  return path;
}

TEST(StartLoggedDaemon, AppendsStdoutAndStderrToTheLog) {
  const std::string log = TempLog("logged-daemon");
  ASSERT_TRUE(base::WriteFileAtomically(log, "before\n").ok());
  StatusOr<ChildProcess> child =
      StartLoggedDaemon({"/bin/sh", "-c", "echo out; echo err >&2"}, log);
  ASSERT_TRUE(child.ok()) << child.status();
  ASSERT_TRUE(child->WaitForSuccess(std::chrono::milliseconds(10000)).ok());
  EXPECT_EQ(*base::ReadFile(log), "before\nout\nerr\n");
  std::filesystem::remove(log);
}

TEST(LogFileTail, KeepsTheLastLinesAndIsEmptyForAMissingFile) {
  const std::string log = TempLog("log-tail");
  ASSERT_TRUE(base::WriteFileAtomically(log, "1\n2\n3\n4\n").ok());
  EXPECT_EQ(LogFileTail(log, 2), "3\n4\n");
  EXPECT_EQ(LogFileTail(log, 10), "1\n2\n3\n4\n");
  EXPECT_EQ(LogFileTail(log, 0), "");
  std::filesystem::remove(log);
  EXPECT_EQ(LogFileTail(log, 2), "");
}

}  // namespace
}  // namespace fedec::testing
