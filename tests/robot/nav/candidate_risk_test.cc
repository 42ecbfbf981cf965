#include "robot/nav/candidate_risk.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

ControlSequence Constant(double v, double omega) { return ControlSequence(8, Control{v, omega}); }

TEST(ActionDistanceSquared, ScalesEachControlByItsLimit) {
  const ControlLimits limits{2.0, 0.5};
  EXPECT_NEAR(ActionDistanceSquared(Constant(1, 0), Constant(0, 0), limits), 8 * 0.25, 1e-12);
  EXPECT_NEAR(ActionDistanceSquared(Constant(0, 0.5), Constant(0, 0), limits), 8 * 1.0, 1e-12);
}

TEST(NeighbourhoodRisk, RejectsALowPCandidateWhoseNeighboursCollide) {
  // Five nearly straight candidates the model says collide but one (p 0.05, the cheapest
  // by its own p), and four hard left turns it says are safe (p 0.2).
  const std::vector<ControlSequence> c = {Constant(1, 0.00), Constant(1, 0.05),  Constant(1, -0.05),
                                          Constant(1, 0.02), Constant(1, -0.02), Constant(1, 1.0),
                                          Constant(1, 0.95), Constant(1, 0.9),   Constant(1, 0.85)};
  const std::vector<double> p = {0.9, 0.8, 0.85, 0.05, 0.9, 0.2, 0.2, 0.2, 0.2};
  const std::vector<double> risk = NeighbourhoodRisk(c, p, ControlLimits{}, 3);
  EXPECT_GE(risk[3], 0.85);  // The misjudged one is no longer the safest...
  // Exact on every CPU: a risk is the max of copied p values; the turns' neighbours are turns.
  for (size_t i = 5; i < 9; ++i) EXPECT_DOUBLE_EQ(risk[i], 0.2) << i;  // ...the turns are.
}

TEST(NeighbourhoodRisk, KeepsASafeRegionSafe) {
  std::vector<ControlSequence> c;
  std::vector<double> p;
  for (int k = 0; k < 5; ++k) c.push_back(Constant(1, -1.0 + 0.02 * k)), p.push_back(0.1);
  for (int k = 0; k < 5; ++k) c.push_back(Constant(1, 1.0 - 0.02 * k)), p.push_back(0.9);
  const std::vector<double> risk = NeighbourhoodRisk(c, p, ControlLimits{}, 4);
  // Exact on every CPU: a risk is the max of copied p values (both loops).
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(risk[static_cast<size_t>(k)], 0.1) << k;
  for (int k = 5; k < 10; ++k) EXPECT_DOUBLE_EQ(risk[static_cast<size_t>(k)], 0.9) << k;
}

TEST(NeighbourhoodRisk, ZeroNeighboursIsEachCandidatesOwnP) {
  const std::vector<ControlSequence> c = {Constant(1, 0), Constant(1, 0.01)};
  const std::vector<double> p = {0.7, 0.1};
  // Exact on every CPU: with no neighbours the risk is a copy of p.
  EXPECT_EQ(NeighbourhoodRisk(c, p, ControlLimits{}, 0), p);
}

TEST(MppiMean, WeighsEachCandidateByExpOfMinusItsCostOverTheTemperature) {
  // Costs 0 and T ln 3: weights 3/4 and 1/4.
  const double temperature = 2.0;
  const std::vector<ControlSequence> c = {Constant(1, 1), Constant(0, -1)};
  const std::vector<double> cost = {5.0, 5.0 + temperature * std::log(3.0)};
  std::vector<double> w;
  const ControlSequence mean = MppiMean(c, cost, temperature, &w);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0], 0.75, 1e-12);
  EXPECT_NEAR(w[1], 0.25, 1e-12);
  ASSERT_EQ(mean.size(), 8u);
  for (const Control& u : mean) {
    EXPECT_NEAR(u.v_m_per_s, 0.75, 1e-12);
    EXPECT_NEAR(u.omega_rad_per_s, 0.5, 1e-12);
  }
}

TEST(MppiMean, AtALowTemperatureIsTheCheapestCandidate) {
  const std::vector<ControlSequence> c = {Constant(1, 1), Constant(0.5, -1), Constant(0, 0)};
  const ControlSequence mean = MppiMean(c, std::vector<double>{3, 1, 2}, 1e-3);
  for (const Control& u : mean) {
    EXPECT_NEAR(u.v_m_per_s, 0.5, 1e-9);
    EXPECT_NEAR(u.omega_rad_per_s, -1, 1e-9);
  }
}

}  // namespace
}  // namespace fedec::robot::nav
