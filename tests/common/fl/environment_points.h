// Test fleets for the eps rules: robots' mean embeddings grouped by environment, and the
// check that an eps recovers the environments.
#ifndef FEDEC_TESTS_COMMON_FL_ENVIRONMENT_POINTS_H_
#define FEDEC_TESTS_COMMON_FL_ENVIRONMENT_POINTS_H_

#include <random>
#include <vector>

#include "common/fl/adjusted_rand_index.h"
#include "common/fl/dbscan.h"
#include "common/fl/pairwise_distance.h"
#include "gtest/gtest.h"

namespace fedec::fl {

struct EnvironmentPoints {
  int dim = 16;
  std::vector<float> points;  // Row-major, one robot a row.
  std::vector<int> truth;     // Each robot's environment.
  PointMatrix View() const { return {points.data(), static_cast<int64_t>(truth.size()), dim}; }
};

// Three environments of three robots, one robot of each a little farther from the other
// two (the shape that made the knee rule cut environments apart), far apart from each
// other.
inline EnvironmentPoints ThreeEnvironmentsWithAnOuterRobotEach() {
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  EnvironmentPoints e;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> centre(static_cast<size_t>(e.dim));
    for (float& v : centre) v = 3 * normal(rng);
    for (int r = 0; r < 3; ++r) {
      const float spread = r == 2 ? 0.12f : 0.03f;
      for (int d = 0; d < e.dim; ++d) e.points.push_back(centre[d] + spread * normal(rng));
      e.truth.push_back(c);
    }
  }
  return e;
}

// DBSCAN at eps (min_pts 2) puts every robot in its environment's cluster, none in noise.
inline void ExpectRecoversEnvironments(const EnvironmentPoints& e, double eps) {
  auto dbscan = Dbscan(e.View(), {eps, 2, 1});
  ASSERT_TRUE(dbscan.ok()) << dbscan.status();
  EXPECT_EQ(dbscan->noise_points, 0);
  auto ari = AdjustedRandIndex(e.truth, dbscan->labels);
  ASSERT_TRUE(ari.ok()) << ari.status();
  EXPECT_NEAR(*ari, 1.0, 1e-9);
}

}  // namespace fedec::fl

#endif  // FEDEC_TESTS_COMMON_FL_ENVIRONMENT_POINTS_H_
