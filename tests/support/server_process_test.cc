#include "tests/support/server_process.h"

#include "gtest/gtest.h"

namespace fedec::testing {
namespace {

TEST(MetricValue, FindsASampleByItsFullNameAndLabels) {
  const std::string text =
      "# HELP a_total x\n# TYPE a_total counter\na_total 12\n"
      "b_total{reason=\"x\"} 3\nb_total{reason=\"y\"} 4.5\nab_total 7\n";
  EXPECT_EQ(MetricValue(text, "a_total"), 12);
  EXPECT_EQ(MetricValue(text, "ab_total"), 7);
  EXPECT_EQ(MetricValue(text, "b_total{reason=\"y\"}"), 4.5);
  EXPECT_EQ(MetricValue(text, "b_total"), std::nullopt) << "labels are part of the name";
  EXPECT_EQ(MetricValue(text, "c_total"), std::nullopt);
}

}  // namespace
}  // namespace fedec::testing
