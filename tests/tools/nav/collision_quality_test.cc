#include "tools/nav/collision_quality.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::nav {
namespace {

TEST(CollisionQuality, PerfectSeparationHasAucOneAndReversedZero) {
  CollisionQuality good, reversed;
  for (double p : {0.9, 0.8}) {
    good.Add(p, true);
    reversed.Add(1 - p, true);
  }
  for (double p : {0.1, 0.2, 0.3}) {
    good.Add(p, false);
    reversed.Add(1 - p, false);
  }
  EXPECT_DOUBLE_EQ(good.Auc(), 1.0);
  EXPECT_DOUBLE_EQ(reversed.Auc(), 0.0);
}

TEST(CollisionQuality, AucCountsTiesAsHalfAndMatchesAHandCount) {
  CollisionQuality q;
  q.Add(0.5, true);
  q.Add(0.5, false);
  // DOUBLE_EQ holds on every CPU: both AUCs are exact half-integer rank sums over one division.
  EXPECT_DOUBLE_EQ(q.Auc(), 0.5);
  // Positives 0.8, 0.4; negatives 0.6, 0.2, 0.4: pairs won 0.8 > all 3, 0.4 > 0.2, 0.4 ties
  // 0.4 -> (3 + 1 + 0.5) / 6.
  CollisionQuality h;
  for (double p : {0.8, 0.4}) h.Add(p, true);
  for (double p : {0.6, 0.2, 0.4}) h.Add(p, false);
  EXPECT_DOUBLE_EQ(h.Auc(), 4.5 / 6);
}

TEST(CollisionQuality, PrecisionAndRecallAtAThreshold) {
  CollisionQuality q;
  q.Add(0.9, true);
  q.Add(0.3, true);
  q.Add(0.7, false);
  q.Add(0.1, false);
  // DOUBLE_EQ suffices on every CPU: each is a two-term sum at most, one division (all five).
  EXPECT_DOUBLE_EQ(q.Precision(0.5), 0.5);  // 0.9 and 0.7 flagged, one collided.
  EXPECT_DOUBLE_EQ(q.Recall(0.5), 0.5);     // 0.9 of 0.9 and 0.3.
  EXPECT_DOUBLE_EQ(q.MeanP(true), 0.6);
  EXPECT_DOUBLE_EQ(q.MeanP(false), 0.4);
  const nlohmann::json j = q.ToJson();
  EXPECT_EQ(j["pairs"], 4);
  EXPECT_DOUBLE_EQ(j["positive_rate"].get<double>(), 0.5);
}

TEST(CollisionQuality, UndefinedFiguresAreNaNAndNullInJson) {
  CollisionQuality q;
  q.Add(0.2, false);
  EXPECT_TRUE(std::isnan(q.Auc()));
  EXPECT_TRUE(std::isnan(q.Precision(0.5)));
  EXPECT_TRUE(std::isnan(q.Recall(0.5)));
  EXPECT_TRUE(q.ToJson()["auc"].is_null());
}

}  // namespace
}  // namespace fedec::nav
