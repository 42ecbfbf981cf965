// GCC 12 reports false "may be used uninitialized" warnings inside its own AVX-512
// intrinsics when Eigen's blocked GEMM (used by PartialPivLU) is inlined with -march=native
// (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "robot/nav/sparse_ldlt.h"

#include <random>

#include "Eigen/LU"
#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

// A quasi-definite KKT matrix [H C'; C -delta I] with H (6 x 6) SPD and C (3 x 6), dense
// in its blocks, as the pattern and as values.
struct Kkt {
  std::vector<std::pair<int, int>> pattern;
  Eigen::MatrixXd dense;
};

Kkt RandomKkt(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixXd m(6, 6), c(3, 6);
  for (int i = 0; i < 36; ++i) m.data()[i] = g(rng);
  for (int i = 0; i < 18; ++i) c.data()[i] = g(rng);
  Kkt k;
  k.dense = Eigen::MatrixXd::Zero(9, 9);
  // m * m' is symmetric in exact arithmetic, but Eigen's product computes entry (i, j)
  // and entry (j, i) along different code paths (rows in a vector packet, rows in the
  // scalar tail, with or without FMA), chosen by the vector width of the CPU it was built
  // for: on some CPUs the two differ in the last bit. The tests compare against the mirror of the upper triangle
  // (SparseLdlt stores one triangle), so the lower triangle is a copy of the upper, which
  // is exact on every CPU and build.
  const Eigen::MatrixXd h = m * m.transpose() + Eigen::MatrixXd::Identity(6, 6);
  k.dense.topLeftCorner(6, 6) = h.selfadjointView<Eigen::Upper>();
  k.dense.bottomLeftCorner(3, 6) = c;
  k.dense.topRightCorner(6, 3) = c.transpose();
  k.dense.bottomRightCorner(3, 3) = -1e-8 * Eigen::MatrixXd::Identity(3, 3);
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      if (i <= j && (i < 6 || i == j)) k.pattern.emplace_back(i, j);
    }
  }
  return k;
}

void Fill(const Kkt& k, SparseLdlt* s) {
  s->SetZero();
  for (auto [i, j] : k.pattern) s->Add(i, j, k.dense(i, j));
}

TEST(SparseLdlt, SolvesQuasiDefiniteSystemsLikeDenseLu) {
  const Kkt k = RandomKkt(1);
  SparseLdlt s(9, k.pattern);
  Fill(k, &s);
  // Exact: ToDense copies the values Fill added, and k.dense is symmetric by copying.
  EXPECT_EQ(s.ToDense(), k.dense);
  ASSERT_TRUE(s.Factorize().ok());
  Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(9, -1, 2), x;
  ASSERT_TRUE(s.Solve(rhs, &x).ok());
  const Eigen::VectorXd reference = k.dense.partialPivLu().solve(rhs);
  EXPECT_LT((x - reference).norm() / reference.norm(), 1e-10);
}

TEST(SparseLdlt, AnalysesOnceAndRefactorsNumerically) {
  SparseLdlt s(9, RandomKkt(1).pattern);
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const Kkt k = RandomKkt(seed);
    Fill(k, &s);
    ASSERT_TRUE(s.Factorize().ok());
    Eigen::VectorXd rhs = Eigen::VectorXd::Ones(9), x;
    ASSERT_TRUE(s.Solve(rhs, &x).ok());
    EXPECT_LT((k.dense * x - rhs).norm(), 1e-9) << "seed " << seed;
  }
  EXPECT_EQ(s.analyze_count(), 1);
  EXPECT_EQ(s.factorize_count(), 3);
}

TEST(SparseLdlt, ExplicitZerosStayInThePattern) {
  SparseLdlt s(3, {{0, 2}, {2, 1}});
  EXPECT_EQ(s.nonzeros(), 5);  // Three diagonals and two couplings.
  s.Add(0, 0, 2);
  s.Add(1, 1, 3);
  s.Add(2, 2, 4);
  s.Add(2, 0, 0.0);
  ASSERT_TRUE(s.Factorize().ok());
  Eigen::VectorXd x;
  ASSERT_TRUE(s.Solve(Eigen::Vector3d(2, 3, 4), &x).ok());
  EXPECT_NEAR((x - Eigen::Vector3d::Ones()).norm(), 0, 1e-14);
  EXPECT_EQ(s.Get(1, 2), 0.0);
  EXPECT_EQ(s.Get(0, 1), 0.0);  // Off the pattern.
}

TEST(SparseLdlt, ReportsAZeroPivot) {
  SparseLdlt s(2, {{0, 1}});
  s.Add(1, 1, 1.0);  // A(0, 0) stays 0 and there is no pivoting.
  const Status status = s.Factorize();
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(status.message().find("pivot"), std::string_view::npos) << status;
}

}  // namespace
}  // namespace fedec::robot::nav
