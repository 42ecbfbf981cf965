#include "tools/experiment/pca.h"

#include <cmath>

#include "gtest/gtest.h"

namespace fedec::experiment {
namespace {

TEST(Pca2d, PointsOnALineLieOnTheFirstAxisWithAllTheVariance) {
  std::vector<std::vector<float>> points;
  for (int i = -2; i <= 2; ++i) points.push_back({1.0f * i, 2.0f * i, 0.5f});
  StatusOr<Projection2d> p = Pca2d(points, points);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->explained_variance_ratio[0], 1.0, 1e-9);
  EXPECT_NEAR(p->explained_variance_ratio[1], 0.0, 1e-9);
  for (size_t i = 0; i < points.size(); ++i) {
    const double t = static_cast<double>(i) - 2;
    // Distance along the line from the mean, signed so the largest coordinate is +.
    EXPECT_NEAR(p->points[i][0], t * std::sqrt(5.0), 1e-5);
    EXPECT_NEAR(p->points[i][1], 0.0, 1e-5);
  }
}

TEST(Pca2d, SeparatesTwoGroupsAlongTheFirstAxisAndProjectsNewPointsInTheSameAxes) {
  std::vector<std::vector<float>> fit = {{0, 0, 0}, {0.1f, 0, 0}, {5, 5, 0}, {5.1f, 5, 0}};
  std::vector<std::vector<float>> fresh = {{5, 5.05f, 0}};
  StatusOr<Projection2d> a = Pca2d(fit, fit);
  StatusOr<Projection2d> b = Pca2d(fit, fresh);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(a->points[0][0] * a->points[2][0], 0);  // Opposite sides of the mean.
  EXPECT_NEAR(b->points[0][0], a->points[2][0], 0.2);
}

TEST(Pca2d, RejectsEmptyInputRaggedRowsAndOneDimension) {
  EXPECT_FALSE(Pca2d({}, {}).ok());
  EXPECT_FALSE(Pca2d({{1, 2}, {1}}, {{1, 2}}).ok());
  EXPECT_FALSE(Pca2d({{1}, {2}}, {{1}}).ok());
}

}  // namespace
}  // namespace fedec::experiment
