#include "common/fl/eps_auto.h"

#include <random>
#include <vector>

#include "common/fl/adjusted_rand_index.h"
#include "common/fl/dbscan.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::fl {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A fleet of mean embeddings: `per_cluster[c]` robots around centre c (centres ~N(0,1)^dim,
// robots centre + N(0, sigma^2)^dim), then `noise` robots at their own random centres.
struct Fleet {
  std::vector<float> points;
  std::vector<int> truth;  // Cluster index, or -1 for the lone robots.
  int dim;
  PointMatrix View() const { return {points.data(), static_cast<int64_t>(truth.size()), dim}; }
};

Fleet MakeFleet(const std::vector<int>& per_cluster, int noise, int dim, double sigma,
                uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Fleet f{{}, {}, dim};
  auto add_robot = [&](const std::vector<float>& centre, double s, int label) {
    for (int d = 0; d < dim; ++d) f.points.push_back(centre[d] + s * normal(rng));
    f.truth.push_back(label);
  };
  for (size_t c = 0; c < per_cluster.size(); ++c) {
    std::vector<float> centre(dim);
    for (float& x : centre) x = normal(rng);
    for (int r = 0; r < per_cluster[c]; ++r) add_robot(centre, sigma, static_cast<int>(c));
  }
  for (int r = 0; r < noise; ++r) {
    std::vector<float> centre(dim);
    for (float& x : centre) x = normal(rng);
    add_robot(centre, 0.0, -1);
  }
  return f;
}

double AutoAri(const Fleet& f, int min_pts) {
  StatusOr<EpsChoice> eps = ChooseEps(f.View(), min_pts);
  CHECK_OK(eps.status());
  StatusOr<DbscanResult> r = Dbscan(f.View(), {eps->eps, min_pts, 2, 512});
  CHECK_OK(r.status());
  return AdjustedRandIndex(f.truth, r->labels).value();
}

TEST(KneeIndex, FindsTheLastPointBeforeTheSteepRise) {
  EXPECT_EQ(KneeIndex({1.0, 1.0, 1.1, 1.2, 1.3, 10.0, 12.0}), 4);
  EXPECT_EQ(KneeIndex({0.1, 0.2, 0.3, 9.0}), 2);
  EXPECT_EQ(KneeIndex({1.0, 2.0, 3.0, 4.0}), -1);  // A straight line has no knee.
  EXPECT_EQ(KneeIndex({1.0, 1.0}), -1);
}

TEST(KDistances, CountsThePointItselfAsTheFirstNeighbour) {
  std::vector<float> v = {0.0f, 1.0f, 3.0f, 7.0f};
  PointMatrix m{v.data(), 4, 1};
  EXPECT_THAT(KDistances(m, 1).value(), ElementsAre(0.0, 0.0, 0.0, 0.0));
  EXPECT_THAT(KDistances(m, 2).value(), ElementsAre(1.0, 1.0, 2.0, 4.0));
  EXPECT_THAT(KDistances(m, 3).value(), ElementsAre(3.0, 2.0, 3.0, 6.0));
}

TEST(KDistances, GemmPathAgreesWithExactPathOnLargeInputs) {
  Fleet f = MakeFleet({700, 700, 700}, 50, 32, 0.05, 3);  // 2150 > the exact limit.
  StatusOr<std::vector<double>> gemm = KDistances(f.View(), 4);
  ASSERT_TRUE(gemm.ok());
  // Spot-check rows against the exact computation.
  for (int64_t i : {0, 1234, 2149}) {
    std::vector<double> d;
    for (int64_t j = 0; j < f.View().rows; ++j) {
      d.push_back(std::sqrt(ExactSquaredDistance(f.View().Row(i), f.View().Row(j), 32)));
    }
    std::nth_element(d.begin(), d.begin() + 3, d.end());
    EXPECT_THAT((*gemm)[i], DoubleNear(d[3], 1e-4 * d[3] + 1e-6)) << i;
  }
}

TEST(ChooseEps, RecoversThreeEnvironmentsOfAPaperSizedFleet) {
  // The paper's fleet: 9 robots, three per environment, min_pts = 2; plus 2 outsiders.
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    EXPECT_EQ(AutoAri(MakeFleet({3, 3, 3}, 0, 512, 0.05, seed), 2), 1.0) << seed;
    EXPECT_EQ(AutoAri(MakeFleet({3, 3, 3}, 2, 512, 0.05, seed), 2), 1.0) << seed;
    EXPECT_EQ(AutoAri(MakeFleet({4, 4, 3}, 0, 64, 0.1, seed), 2), 1.0) << seed;
  }
}

TEST(ChooseEps, RecoversBlobsWithOutliersAtLargerScale) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    EXPECT_EQ(AutoAri(MakeFleet({60, 40, 50, 30}, 12, 128, 0.05, seed), 5), 1.0) << seed;
  }
}

TEST(ChooseEps, TakesTheKneeWhenThereIsAnOutlierTail) {
  std::vector<float> v = {0.0f, 0.1f, 0.2f, 0.3f, 5.0f, 5.1f, 5.2f, 20.0f, 40.0f};
  StatusOr<EpsChoice> c = ChooseEps(PointMatrix{v.data(), 9, 1}, 2);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->flat_tail);
  EXPECT_THAT(c->eps, DoubleNear(0.1 * (1 + kEpsSlack), 1e-6));
  std::vector<float> flat = {0.0f, 0.1f, 0.2f, 5.0f, 5.15f, 5.3f};
  c = ChooseEps(PointMatrix{flat.data(), 6, 1}, 2);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->flat_tail);
  EXPECT_THAT(c->eps, DoubleNear(0.15 * (1 + kEpsSlack), 1e-6));
}

TEST(ChooseEps, RejectsIdenticalPointsAndBadK) {
  std::vector<float> v = {1.0f, 1.0f, 1.0f};
  StatusOr<EpsChoice> c = ChooseEps(PointMatrix{v.data(), 3, 1}, 2);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(std::string(c.status().message()), HasSubstr("coincide"));
  c = ChooseEps(PointMatrix{v.data(), 3, 1}, 4);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(std::string(c.status().message()), HasSubstr("k = 4 needs 1 <= k <= 3"));
}

}  // namespace
}  // namespace fedec::fl
