#include "common/data/sample_cache.h"

#include "gtest/gtest.h"
#include "tests/common/data/test_samples.h"

namespace fedec::data {
namespace {

using testing_util::MakeSample;

TEST(SampleCache, EvictsLeastRecentlyUsedToStayWithinBudget) {
  const size_t one = SampleCache::CostBytes(MakeSample(0, true));
  SampleCache cache(2 * one + one / 2);
  cache.Insert(0, MakeSample(0, true));
  cache.Insert(1, MakeSample(1, true));
  ASSERT_TRUE(cache.Lookup(0).has_value());  // 0 is now more recent than 1.
  cache.Insert(2, MakeSample(2, true));
  EXPECT_TRUE(cache.Lookup(0).has_value());
  EXPECT_FALSE(cache.Lookup(1).has_value());
  EXPECT_TRUE(cache.Lookup(2).has_value());
  EXPECT_LE(cache.used_bytes(), cache.budget_bytes());
}

TEST(SampleCache, ZeroBudgetCachesNothing) {
  SampleCache cache(0);
  cache.Insert(0, MakeSample(0, false));
  EXPECT_FALSE(cache.Lookup(0).has_value());
  EXPECT_EQ(cache.used_bytes(), 0u);
}

TEST(SampleCache, ReinsertingAKeyDoesNotDoubleCount) {
  SampleCache cache(size_t{1} << 20);
  cache.Insert(3, MakeSample(0, false));
  cache.Insert(3, MakeSample(1, false));
  EXPECT_EQ(cache.used_bytes(), SampleCache::CostBytes(MakeSample(1, false)));
}

}  // namespace
}  // namespace fedec::data
