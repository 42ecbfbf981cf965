#include "common/fl/cluster_identity.h"

#include <limits>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::fl {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;
using ::testing::UnorderedElementsAre;

TEST(MatchClusters, KeepsIdsWhenDbscanRenumbersTheSameGroups) {
  // Last round: forest robots f* were cluster 7, park robots p* cluster 3.
  std::map<std::string, int> previous = {{"f1", 7}, {"f2", 7}, {"f3", 7},
                                         {"p1", 3}, {"p2", 3}, {"p3", 3}};
  // This round DBSCAN saw the park first: park = label 0, forest = label 1.
  std::vector<std::string> robots = {"p1", "p2", "p3", "f1", "f2", "f3"};
  std::vector<int> labels = {0, 0, 0, 1, 1, 1};
  StatusOr<ClusterIdMapping> m = MatchClusters(previous, robots, labels, 2, 8);
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->stable_id, ElementsAre(3, 7));
  EXPECT_EQ(m->next_id, 8);
  EXPECT_EQ(m->robot_ids.at("f2"), 7);
}

TEST(MatchClusters, SplitKeepsTheIdForTheLargerPartAndNewClustersGetFreshIds) {
  std::map<std::string, int> previous = {{"a", 0}, {"b", 0}, {"c", 0}, {"d", 0}, {"e", 0}};
  std::vector<std::string> robots = {"a", "b", "c", "d", "e", "new1", "new2"};
  // a, b -> label 0; c, d, e -> label 1 (larger part of old 0); new robots -> label 2.
  std::vector<int> labels = {0, 0, 1, 1, 1, 2, 2};
  StatusOr<ClusterIdMapping> m = MatchClusters(previous, robots, labels, 3, 1);
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->stable_id, ElementsAre(1, 0, 2));
  EXPECT_EQ(m->next_id, 3);
}

TEST(MatchClusters, TiesGoToTheLowerOldIdThenTheLowerNewLabel) {
  // A merge of two old clusters of equal size: the merged cluster keeps the lower id.
  std::map<std::string, int> previous = {{"a", 5}, {"b", 2}};
  std::vector<std::string> robots = {"a", "b"};
  StatusOr<ClusterIdMapping> m = MatchClusters(previous, robots, std::vector<int>{0, 0}, 1, 6);
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->stable_id, ElementsAre(2));
  // Two new clusters each with one robot of old 4: the lower new label keeps 4.
  previous = {{"x", 4}, {"y", 4}};
  robots = {"y", "x"};
  m = MatchClusters(previous, robots, std::vector<int>{1, 0}, 2, 5);
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->stable_id, ElementsAre(4, 5));
}

TEST(MatchClusters, NoiseRobotsHaveNoIdAndIdsAreNeverReused) {
  std::map<std::string, int> previous = {{"a", 9}};
  std::vector<std::string> robots = {"a", "b", "c"};
  StatusOr<ClusterIdMapping> m =
      MatchClusters(previous, robots, std::vector<int>{kNoise, 0, 0}, 1, 3);
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->stable_id, ElementsAre(10));  // 9 retired with a's noise; 3..9 taken.
  EXPECT_THAT(m->robot_ids, UnorderedElementsAre(Pair("b", 10), Pair("c", 10)));
}

TEST(MatchClusters, RejectsMismatchedSizesAndLabelsOutOfRange) {
  std::vector<std::string> robots = {"a", "b"};
  EXPECT_THAT(std::string(MatchClusters({}, robots, std::vector<int>{0}, 1, 0)
                              .status().message()),
              HasSubstr("2 robots but 1 labels"));
  EXPECT_THAT(std::string(MatchClusters({}, robots, std::vector<int>{0, 4}, 2, 0)
                              .status().message()),
              HasSubstr("robot b has label 4 of 2"));
}

class AssignJoinTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Cluster 0 around x = 0.5 (points 0-2), cluster 1 around x = 10.5 (points 3-5),
    // point 6 noise at x = 30; min_pts 3, eps 1.5: points 0 (x = 0) and 2 (x = 1.6) have
    // two neighbours each, themselves included, and are border points of cluster 0.
    points_ = {0.0f, 0.5f, 1.6f, 10.0f, 10.5f, 11.0f, 30.0f};
    StatusOr<DbscanResult> r = Dbscan(View(), {1.5, 3, 1, 512});
    CHECK_OK(r.status());
    clustering_ = *r;
  }
  PointMatrix View() const { return {points_.data(), 7, 1}; }
  int Join(float x) {
    std::vector<float> e = {x};
    return AssignJoin(e, View(), clustering_, 1.5).value();
  }
  std::vector<float> points_;
  DbscanResult clustering_;
};

TEST_F(AssignJoinTest, JoinsTheClusterOfTheNearestCorePointWithinEps) {
  ASSERT_THAT(clustering_.labels, ElementsAre(0, 0, 0, 1, 1, 1, kNoise));
  ASSERT_THAT(clustering_.is_core, ElementsAre(0, 1, 0, 1, 1, 1, 0));
  EXPECT_EQ(Join(0.2f), 0);
  EXPECT_EQ(Join(12.0f), 1);
  EXPECT_EQ(Join(12.5f), 1);    // Exactly eps from the core point at 11.
  EXPECT_EQ(Join(-1.0f), 0);     // Nearest is border point 0; core point 0.5 is in eps.
  EXPECT_EQ(Join(2.5f), kNoise);  // Within eps of border point 1.6 only: border points
                                  // do not extend a cluster.
  EXPECT_EQ(Join(30.0f), kNoise);  // On the noise point.
  EXPECT_EQ(Join(5.0f), kNoise);
}

TEST_F(AssignJoinTest, RejectsWrongDimensionAndNonFiniteEmbeddings) {
  std::vector<float> two = {1.0f, 2.0f};
  EXPECT_THAT(std::string(AssignJoin(two, View(), clustering_, 1.5).status().message()),
              HasSubstr("embedding of length 2, clusters have 1"));
  std::vector<float> nan = {std::numeric_limits<float>::quiet_NaN()};
  EXPECT_THAT(std::string(AssignJoin(nan, View(), clustering_, 1.5).status().message()),
              HasSubstr("value 0 is nan"));
}

}  // namespace
}  // namespace fedec::fl
