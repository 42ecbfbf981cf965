#include "common/base/shutdown.h"

#include <poll.h>
#include <signal.h>

#include <cstdlib>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

// Each case runs in a child process (EXPECT_EXIT) so that the handlers and the flag do
// not leak into other tests; the exit code says which step failed.
[[noreturn]] void SigtermSetsFlagAndWakesPoller() {
  if (!InstallShutdownHandlers().ok()) std::_Exit(10);
  if (ShutdownRequested()) std::_Exit(11);
  ::raise(SIGTERM);
  if (!ShutdownRequested()) std::_Exit(12);
  pollfd p = {ShutdownEventFd(), POLLIN, 0};
  if (::poll(&p, 1, 0) != 1) std::_Exit(13);
  std::_Exit(0);
}

[[noreturn]] void SigpipeIsIgnored() {
  if (!InstallShutdownHandlers().ok()) std::_Exit(10);
  ::raise(SIGPIPE);
  std::_Exit(ShutdownRequested() ? 11 : 0);
}

[[noreturn]] void RequestShutdownActsLikeTheSignal() {
  if (!InstallShutdownHandlers().ok()) std::_Exit(10);
  RequestShutdown();
  std::_Exit(ShutdownRequested() ? 0 : 11);
}

TEST(ShutdownDeathTest, SigtermSetsTheFlagAndWakesThePoller) {
  EXPECT_EXIT(SigtermSetsFlagAndWakesPoller(), ::testing::ExitedWithCode(0), "");
}

TEST(ShutdownDeathTest, SigpipeIsIgnored) {
  EXPECT_EXIT(SigpipeIsIgnored(), ::testing::ExitedWithCode(0), "");
}

TEST(ShutdownDeathTest, RequestShutdownActsLikeTheSignal) {
  EXPECT_EXIT(RequestShutdownActsLikeTheSignal(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace fedec::base
