#include "tests/support/veth_namespace.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "common/base/shell_command.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

std::string Output(const std::string& command) {
  return base::RunShell(command + " 2>/dev/null").output;
}

// Subnets of these tests: 10.216.x, which no suite or bench uses.
class VethNamespaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // deploy/bootstrap.sh installs iproute2 and CI runs as root: skipped only elsewhere.
    if (std::string why = VethNamespace::WhyUnavailable(); !why.empty()) GTEST_SKIP() << why;
  }
};

// What the reliability suite met (issue 18's "load flake" of F3): a run killed before its
// destructors left a namespace whose host end kept <subnet>.1 and its route; the next run
// given that subnet made a second link that answered no SYN.
TEST_F(VethNamespaceTest, TheNamespaceOfAKilledProcessIsReapedAndItsSubnetFreed) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto* leaked = new VethNamespace({.subnet = "10.216.1"});  // No destructor: _exit.
    _exit(leaked->error().empty() ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string leaked_name = fmt::format("fedec-ns-{}-", child);
  ASSERT_THAT(Output("ip netns list"), HasSubstr(leaked_name));
  ASSERT_THAT(Output("ip -o -4 addr show to 10.216.1.0/30"), Not(IsEmpty()));

  VethNamespace next({.subnet = "10.216.1"});

  EXPECT_EQ(next.error(), "");
  EXPECT_THAT(Output("ip netns list"), Not(HasSubstr(leaked_name)));
  EXPECT_THAT(Output("ip -o -4 addr show to 10.216.1.0/30"), HasSubstr(next.host_address()));
  EXPECT_EQ(VethNamespace::ReapOrphans(), 0);
}

TEST_F(VethNamespaceTest, ASubnetALiveNamespaceHoldsIsRefusedByName) {
  VethNamespace first({.subnet = "10.216.2"});
  ASSERT_EQ(first.error(), "");

  VethNamespace second({.subnet = "10.216.2"});

  EXPECT_THAT(second.error(), HasSubstr("subnet 10.216.2.0/30 is already on this host"));
  EXPECT_EQ(second.fd(), -1);
  // The refused one removed nothing of the first.
  EXPECT_THAT(Output("ip netns list"), HasSubstr(first.name()));
}

TEST_F(VethNamespaceTest, DestructionRemovesTheNamespaceAndTheHostEnd) {
  std::string name;
  {
    VethNamespace ns({.subnet = "10.216.3"});
    ASSERT_EQ(ns.error(), "");
    name = ns.name();
    ASSERT_THAT(Output("ip netns list"), HasSubstr(name));
  }
  EXPECT_THAT(Output("ip netns list"), Not(HasSubstr(name)));
  EXPECT_THAT(Output("ip -o -4 addr show to 10.216.3.0/30"), IsEmpty());
}

}  // namespace
}  // namespace fedec::testing
