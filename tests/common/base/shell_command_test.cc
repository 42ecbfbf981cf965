#include "common/base/shell_command.h"

#include <gtest/gtest.h>

#include <string>

namespace fedec::base {
namespace {

TEST(RunShell, CollectsStandardOutputAndTheExitCode) {
  const ShellResult r = RunShell("printf 'a\\nb'; exit 3");
  EXPECT_EQ(r.output, "a\nb");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(RunShell("true").ok());
}

TEST(RunShell, LeavesStandardErrorToTheCommandsRedirection) {
  EXPECT_EQ(RunShell("echo out; echo err 2>/dev/null >&2").output, "out\n");
  EXPECT_EQ(RunShell("(echo err >&2) 2>&1").output, "err\n");
}

TEST(RunShell, OutputLargerThanAPipeBufferArrivesWhole) {
  const ShellResult r = RunShell("head -c 300000 /dev/zero");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.output, std::string(300000, '\0'));
}

TEST(RunShell, AKilledCommandHasNoExitCode) {
  EXPECT_EQ(RunShell("kill -9 $$").exit_code, -1);
}

}  // namespace
}  // namespace fedec::base
