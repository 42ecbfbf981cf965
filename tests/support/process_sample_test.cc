#include "tests/support/process_sample.h"

#include <unistd.h>

#include <vector>

#include "gtest/gtest.h"

namespace fedec::testing {
namespace {

TEST(SampleProcess, SeesThisProcessGrowAndItsDescriptors) {
  StatusOr<ProcessSample> before = SampleProcess(::getpid());
  ASSERT_TRUE(before.ok()) << before.status();
  std::vector<char> block(64 << 20, 1);  // Touched: 64 MiB resident.
  int fd = ::dup(0);
  StatusOr<ProcessSample> after = SampleProcess(::getpid());
  ASSERT_TRUE(after.ok());
  EXPECT_GE(after->peak_rss_mb, before->peak_rss_mb + 60) << static_cast<int>(block[12345]);
  EXPECT_GE(after->peak_rss_mb, after->rss_mb);
  EXPECT_EQ(after->open_fds, before->open_fds + 1);
  EXPECT_GE(after->threads, 1);
  EXPECT_GE(after->cpu_s, 0);
  ::close(fd);
}

TEST(SampleProcess, AProcessThatDoesNotExistIsAnError) {
  EXPECT_FALSE(SampleProcess(0x7ffffff0).ok());
}

}  // namespace
}  // namespace fedec::testing
