#include "common/base/descriptors.h"

#include <sys/resource.h>
#include <unistd.h>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

TEST(OpenDescriptorCount, CountsAPipeAndItsClose) {
  StatusOr<int> before = OpenDescriptorCount(::getpid());
  ASSERT_TRUE(before.ok()) << before.status();
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_EQ(*OpenDescriptorCount(::getpid()), *before + 2);
  close(fds[0]);
  close(fds[1]);
  EXPECT_EQ(*OpenDescriptorCount(::getpid()), *before);
}

// Lowers the soft limit for one test (the hard one stays, so it can be raised back).
class SoftLimit : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &saved_), 0);
    if (saved_.rlim_max != RLIM_INFINITY && saved_.rlim_max < 200) {
      GTEST_SKIP() << "hard RLIMIT_NOFILE " << saved_.rlim_max << " is too low to test";
    }
    rlimit low = saved_;
    low.rlim_cur = 100;
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  }
  void TearDown() override { setrlimit(RLIMIT_NOFILE, &saved_); }
  rlimit saved_{};
};

TEST_F(SoftLimit, CurrentLimitSeesASetrlimit) { EXPECT_EQ(CurrentDescriptorLimit().soft, 100); }

TEST_F(SoftLimit, RaiseNeverLowers) {
  StatusOr<std::optional<int64_t>> soft = RaiseDescriptorLimit(10);
  ASSERT_TRUE(soft.ok()) << soft.status();
  EXPECT_EQ(*soft, 100);
  EXPECT_EQ(CurrentDescriptorLimit().soft, 100);
}

TEST_F(SoftLimit, RaiseGoesToTheWantedValue) {
  EXPECT_EQ(*RaiseDescriptorLimit(150), 150);
  EXPECT_EQ(CurrentDescriptorLimit().soft, 150);
}

TEST_F(SoftLimit, RaiseStopsAtTheHardLimit) {
  if (saved_.rlim_max == RLIM_INFINITY) {
    // Root may lower the hard limit for the test and raise it back in TearDown.
    if (geteuid() != 0) GTEST_SKIP() << "no hard limit, and only root could set one";
    rlimit finite = {100, 1000};
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &finite), 0);
    EXPECT_EQ(*RaiseDescriptorLimit(2000), 1000);
    return;
  }
  const int64_t hard = static_cast<int64_t>(saved_.rlim_max);
  EXPECT_EQ(*RaiseDescriptorLimit(hard + 1000), hard);
}

}  // namespace
}  // namespace fedec::base
