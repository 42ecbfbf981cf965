#include "common/base/check.h"

#include "common/base/status.h"
#include "gtest/gtest.h"

namespace fedec {
namespace {

TEST(Check, PassingChecksDoNothing) {
  CHECK(1 + 1 == 2) << "never printed";
  CHECK_EQ(3, 3);
  CHECK_LT(1, 2);
  CHECK_GE(2, 2);
  CHECK_OK(OkStatus());
}

TEST(CheckDeathTest, FailingCheckPrintsConditionAndMessage) {
  EXPECT_DEATH(CHECK(2 < 1) << "tensor " << 7, "CHECK failed: 2 < 1 tensor 7");
}

TEST(CheckDeathTest, FailingComparisonPrintsBothValues) {
  int a = 3, b = 4;
  EXPECT_DEATH(CHECK_EQ(a, b) << "sizes", "a == b \\(3 vs 4\\) sizes");
}

TEST(CheckDeathTest, CheckOkPrintsTheStatus) {
  EXPECT_DEATH(CHECK_OK(DataLossError("fsync failed")), "DATA_LOSS: fsync failed");
}

TEST(Check, ConditionIsEvaluatedOnce) {
  int calls = 0;
  auto f = [&] { return ++calls; };
  CHECK(f() == 1);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace fedec
