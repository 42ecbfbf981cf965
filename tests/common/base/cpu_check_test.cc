#include "common/base/cpu_check.h"

#include <cstring>
#include <string>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

bool HasOnlySse(const char* feature) { return std::strncmp(feature, "sse", 3) == 0; }
bool HasEverything(const char*) { return true; }

TEST(CpuCheck, ListsTheBuiltExtensionsTheCpuDenies) {
  const char* const built[] = {"sse4.2", "avx", "avx2", "fma", nullptr};
  const char* missing[4];
  const int n = MissingCpuFeatures(built, HasOnlySse, missing);
  ASSERT_EQ(n, 3);
  EXPECT_STREQ(missing[0], "avx");
  EXPECT_STREQ(missing[1], "avx2");
  EXPECT_STREQ(missing[2], "fma");
  EXPECT_EQ(MissingCpuFeatures(built, HasEverything, missing), 0);
}

TEST(CpuCheck, MessageNamesTheArchTheMissingExtensionsAndTheWayOut) {
  const char* const missing[] = {"avx2", "fma"};
  char buf[512];
  const std::string m = FormatMissingCpuFeatures("fedec-robot", "x86-64-v3", missing, 2, buf,
                                                 sizeof buf);
  EXPECT_NE(m.find("fedec-robot was built for -march=x86-64-v3"), std::string::npos) << m;
  EXPECT_NE(m.find("lacks avx2, fma"), std::string::npos) << m;
  EXPECT_NE(m.find("-DFEDEC_ARCH=x86-64-v2"), std::string::npos) << m;
}

TEST(CpuCheck, MessageIsTruncatedNotOverrunInASmallBuffer) {
  const char* const missing[] = {"avx512f", "avx512bw", "avx512vl"};
  char buf[24];
  std::memset(buf, 'x', sizeof buf);
  FormatMissingCpuFeatures("fedec", "native", missing, 3, buf, sizeof buf);
  EXPECT_EQ(std::strlen(buf), sizeof buf - 1);
}

TEST(CpuCheck, TheMachineRunningTheTestsHasWhatTheBuildTargets) {
  // The tests run where they were built for, so nothing may be missing here; were the
  // table in CpuSupports short of a name the build uses, this would fail too.
  const char* missing[64];
  const int n = MissingCpuFeatures(kBuiltCpuFeatures, CpuSupports, missing);
  EXPECT_EQ(n, 0) << "first missing: " << (n ? missing[0] : "");
}

TEST(CpuCheck, UnknownNamesCountAsMissing) {
#if defined(__x86_64__)
  EXPECT_FALSE(CpuSupports("no-such-extension"));
#endif
  EXPECT_TRUE(CpuSupports("avx") || !CpuSupports("avx2")) << "avx2 implies avx";
}

}  // namespace
}  // namespace fedec::base
