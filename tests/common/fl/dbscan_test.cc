#include "common/fl/dbscan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/fl/sklearn_reference.h"

namespace fedec::fl {
namespace {

using ::testing::ElementsAreArray;
using ::testing::HasSubstr;

PointMatrix View(const std::vector<float>& v, int dim) {
  return {v.data(), static_cast<int64_t>(v.size()) / dim, dim};
}

std::vector<int> Labels(const std::vector<float>& v, int dim, double eps, int min_pts,
                        int threads = 2, int block_rows = 512) {
  StatusOr<DbscanResult> r = Dbscan(View(v, dim), {eps, min_pts, threads, block_rows});
  CHECK_OK(r.status());
  return r->labels;
}

// k Gaussian blobs in `dim` dimensions, point i in blob i % k, plus `outliers` uniform
// points far away.
std::vector<float> Blobs(int n, int dim, int k, double sigma, int outliers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> far(-40.0f, 40.0f);
  std::vector<float> centres(static_cast<size_t>(k * dim));
  for (float& c : centres) c = 10.0f * normal(rng);
  std::vector<float> x;
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < dim; ++d) {
      x.push_back(centres[(i % k) * dim + d] + static_cast<float>(sigma) * normal(rng));
    }
  }
  for (int i = 0; i < outliers * dim; ++i) x.push_back(far(rng));
  return x;
}

TEST(Dbscan, BorderPointReachedByTwoClustersJoinsTheLowerNumbered) {
  // Cluster 0 = indices 0-4 around 3.5, cluster 1 = indices 6-10 around 0.5; point 5 at
  // 2.0 is exactly eps from a core of each (sklearn: label 0 in both index orders).
  std::vector<float> v = {3.0f, 3.25f, 3.5f, 3.75f, 4.0f, 2.0f,
                          0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 7.0f};
  EXPECT_THAT(Labels(v, 1, 1.0, 4), ElementsAreArray({0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, -1}));
  std::vector<float> swapped = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 2.0f,
                                3.0f, 3.25f, 3.5f, 3.75f, 4.0f, 7.0f};
  EXPECT_THAT(Labels(swapped, 1, 1.0, 4),
              ElementsAreArray({0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, -1}));
}

TEST(Dbscan, DistanceExactlyEpsIsANeighbourEvenFarFromTheOrigin) {
  // GEMM distances of points near 1000 carry rounding error far above the gap; the exact
  // recheck must still see |1003 - 1000| = 3 <= eps.
  std::vector<float> v = {1000.0f, 1000.0f, 1003.0f, 1000.0f};
  EXPECT_THAT(Labels(v, 2, 3.0, 2), ElementsAreArray({0, 0}));
  EXPECT_THAT(Labels(v, 2, 2.9999, 2), ElementsAreArray({-1, -1}));
}

TEST(Dbscan, MinPtsCountsThePointItself) {
  std::vector<float> v = {0.0f, 0.5f, 10.0f};
  EXPECT_THAT(Labels(v, 1, 1.0, 1), ElementsAreArray({0, 0, 1}));   // Every point core.
  EXPECT_THAT(Labels(v, 1, 1.0, 2), ElementsAreArray({0, 0, -1}));
  EXPECT_THAT(Labels(v, 1, 1.0, 3), ElementsAreArray({-1, -1, -1}));
}

TEST(Dbscan, ReportsCoresClustersAndNoise) {
  std::vector<float> v = {0.0f, 0.25f, 0.5f, 1.4f, 9.0f};
  StatusOr<DbscanResult> r = Dbscan(View(v, 1), {1.0, 3, 2, 512});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->labels, ElementsAreArray({0, 0, 0, 0, -1}));
  EXPECT_THAT(r->is_core, ElementsAreArray({1, 1, 1, 0, 0}));
  EXPECT_EQ(r->num_clusters, 1);
  EXPECT_EQ(r->noise_points, 1);
}

TEST(Dbscan, LabelsDoNotDependOnBlockingOrThreads) {
  std::vector<float> v = Blobs(700, 16, 4, 1.5, 40, 7);
  std::vector<int> reference = Labels(v, 16, 6.0, 5, 1, 4096);
  for (int threads : {1, 2}) {
    for (int block : {7, 64, 300}) {
      EXPECT_EQ(Labels(v, 16, 6.0, 5, threads, block), reference)
          << "threads " << threads << " block " << block;
    }
  }
}

TEST(Dbscan, EmptyInputGivesNoClusters) {
  std::vector<float> v;
  StatusOr<DbscanResult> r = Dbscan(PointMatrix{v.data(), 0, 4}, {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->num_clusters, 0);
  EXPECT_TRUE(r->labels.empty());
}

struct BadInput {
  const char* name;
  float value;
  DbscanOptions options;
  const char* message;
};

TEST(Dbscan, RejectsBadOptionsAndPoints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const BadInput cases[] = {
      {"nan point", nan, {1.0, 2, 2, 512}, "point 1 coordinate 0 is nan"},
      {"inf point", inf, {1.0, 2, 2, 512}, "point 1 coordinate 0 is inf"},
      {"zero eps", 1.0f, {0.0, 2, 2, 512}, "eps 0 must be finite and > 0"},
      {"nan eps", 1.0f, {std::nan(""), 2, 2, 512}, "must be finite"},
      {"min_pts 0", 1.0f, {1.0, 0, 2, 512}, "min_pts 0 must be >= 1"},
      {"threads 0", 1.0f, {1.0, 2, 0, 512}, "threads 0"},
  };
  for (const BadInput& c : cases) {
    std::vector<float> v = {0.0f, c.value};
    StatusOr<DbscanResult> r = Dbscan(View(v, 1), c.options);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(std::string(r.status().message()), HasSubstr(c.message)) << c.name;
  }
}

struct SklearnCase {
  const char* name;
  int n, dim, k;
  double sigma;
  int outliers;
  double eps;
  int min_pts;
};

TEST(Dbscan, MatchesScikitLearnLabelForLabel) {
  if (!testing::SklearnAvailable()) GTEST_SKIP() << "/usr/bin/python3 has no sklearn";
  const SklearnCase cases[] = {
      // Overlapping 2-D blobs: many border points and chains between clusters.
      {"2d dense borders", 400, 2, 6, 2.0, 30, 0.9, 5},
      {"2d sparse", 300, 2, 3, 3.0, 20, 1.0, 3},
      {"8d min_pts 2", 250, 8, 5, 1.0, 25, 2.5, 2},
      {"64d blobs", 300, 64, 4, 0.5, 10, 5.0, 4},
      {"512d embeddings", 200, 512, 5, 0.1, 5, 3.2, 3},
      {"min_pts 1", 120, 3, 4, 1.0, 10, 1.0, 1},
  };
  std::vector<testing::DbscanJob> jobs;
  for (const SklearnCase& c : cases) {
    jobs.push_back({Blobs(c.n, c.dim, c.k, c.sigma, c.outliers, 42), c.dim, c.eps, c.min_pts});
  }
  const std::vector<std::vector<int32_t>> expected = testing::SklearnDbscan(jobs);
  for (size_t i = 0; i < jobs.size(); ++i) {
    const SklearnCase& c = cases[i];
    ASSERT_EQ(expected[i].size(), jobs[i].points.size() / c.dim) << c.name << ": sklearn failed";
    // Every case must exercise clusters and noise (or, for min_pts 1, many clusters).
    const int clusters = *std::max_element(expected[i].begin(), expected[i].end()) + 1;
    const auto noise = std::count(expected[i].begin(), expected[i].end(), -1);
    EXPECT_GE(clusters, 4) << c.name;
    EXPECT_TRUE(noise > 0 || c.min_pts == 1) << c.name;
    EXPECT_THAT(Labels(jobs[i].points, c.dim, c.eps, c.min_pts, 2, 64),
                ElementsAreArray(expected[i]))
        << c.name;
  }
}

}  // namespace
}  // namespace fedec::fl
