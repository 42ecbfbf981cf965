#include "robot/nav/kinodynamics.h"

#include <cmath>
#include <numbers>
#include <random>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

Eigen::Vector3d AsVector(const State& s) { return {s.x_m, s.y_m, s.heading_rad}; }

TEST(Kinodynamics, DrivesStraightAtFullTraction) {
  State s{1, 2, 0};
  for (int i = 0; i < 10; ++i) s = Step(s, {1.0, 0.0}, {}, 0.1);
  EXPECT_NEAR(s.x_m, 2.0, 1e-12);
  EXPECT_NEAR(s.y_m, 2.0, 1e-12);
  EXPECT_NEAR(s.heading_rad, 0.0, 1e-12);
}

TEST(Kinodynamics, TractionScalesTranslationAndRotationSeparately) {
  const State s = Step({0, 0, std::numbers::pi / 2}, {2.0, 1.0}, {0.5, 0.25}, 0.1);
  EXPECT_NEAR(s.heading_rad, std::numbers::pi / 2 + 0.025, 1e-12);
  EXPECT_NEAR(std::hypot(s.x_m, s.y_m), 0.1, 1e-12);  // dt mu v.
  const State stuck = Step({3, 4, 1}, {1.0, 1.0}, {0.0, 0.0}, 0.1);
  EXPECT_EQ(stuck.x_m, 3);
  EXPECT_EQ(stuck.y_m, 4);
  EXPECT_EQ(stuck.heading_rad, 1);
}

TEST(Kinodynamics, MidpointStepIsWithinDocumentedErrorOfTheExactArc) {
  const double v = 1.0, w = 1.0, dt = 0.1;
  const State s = Step({0, 0, 0}, {v, w}, {}, dt);
  // Exact constant-curvature motion: radius v / w.
  const double xe = v / w * std::sin(w * dt), ye = v / w * (1 - std::cos(w * dt));
  const double error = std::hypot(s.x_m - xe, s.y_m - ye);
  EXPECT_LE(error, 1.01 * v * dt * (w * dt) * (w * dt) / 24);
  EXPECT_GT(error, 0.5 * v * dt * (w * dt) * (w * dt) / 24);  // The bound is tight.
}

TEST(Kinodynamics, JacobiansMatchCentralFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 2), t(0.1, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const State s{u(rng), u(rng), u(rng)};
    const Control c{u(rng), u(rng)};
    const Traction tr{t(rng), t(rng)};
    StepJacobians j;
    StepWithJacobians(s, c, tr, 0.1, &j);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      State plus = s, minus = s;
      double* p[3] = {&plus.x_m, &plus.y_m, &plus.heading_rad};
      double* m[3] = {&minus.x_m, &minus.y_m, &minus.heading_rad};
      *p[i] += h;
      *m[i] -= h;
      const Eigen::Vector3d fd =
          (AsVector(Step(plus, c, tr, 0.1)) - AsVector(Step(minus, c, tr, 0.1))) / (2 * h);
      EXPECT_LT((fd - j.wrt_state.col(i)).norm(), 1e-8) << "state column " << i;
    }
    for (int i = 0; i < 2; ++i) {
      Control plus = c, minus = c;
      (i == 0 ? plus.v_m_per_s : plus.omega_rad_per_s) += h;
      (i == 0 ? minus.v_m_per_s : minus.omega_rad_per_s) -= h;
      const Eigen::Vector3d fd =
          (AsVector(Step(s, plus, tr, 0.1)) - AsVector(Step(s, minus, tr, 0.1))) / (2 * h);
      EXPECT_LT((fd - j.wrt_control.col(i)).norm(), 1e-8) << "control column " << i;
    }
  }
}

TEST(Kinodynamics, StateDerivativeIsTheModel) {
  const Eigen::Vector3d d = StateDerivative({0, 0, std::numbers::pi / 3}, {2, 3}, {0.5, 0.1});
  EXPECT_NEAR(d.x(), 0.5 * 2 * 0.5, 1e-12);
  EXPECT_NEAR(d.y(), 0.5 * 2 * std::sqrt(3) / 2, 1e-12);
  EXPECT_NEAR(d.z(), 0.3, 1e-12);
}

TEST(Kinodynamics, WrapAngleMapsIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-7.0), -7.0 + 2 * std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace fedec::robot::nav
