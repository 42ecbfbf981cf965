#include "robot/nav/kinodynamics.h"

#include <cmath>
#include <numbers>

#include "common/base/check.h"

namespace fedec::robot::nav {

Eigen::Vector3d StateDerivative(const State& s, const Control& u, const Traction& t) {
  return {t.mu * u.v_m_per_s * std::cos(s.heading_rad),
          t.mu * u.v_m_per_s * std::sin(s.heading_rad), t.nu * u.omega_rad_per_s};
}

State Step(const State& s, const Control& u, const Traction& t, double dt_s) {
  CHECK_GT(dt_s, 0.0);
  const double heading_mid = s.heading_rad + 0.5 * dt_s * t.nu * u.omega_rad_per_s;
  const double ds = dt_s * t.mu * u.v_m_per_s;
  return {s.x_m + ds * std::cos(heading_mid), s.y_m + ds * std::sin(heading_mid),
          s.heading_rad + dt_s * t.nu * u.omega_rad_per_s};
}

State StepWithJacobians(const State& s, const Control& u, const Traction& t, double dt_s,
                        StepJacobians* jacobians) {
  CHECK(jacobians != nullptr);
  const State next = Step(s, u, t, dt_s);
  const double heading_mid = s.heading_rad + 0.5 * dt_s * t.nu * u.omega_rad_per_s;
  const double c = std::cos(heading_mid);
  const double sn = std::sin(heading_mid);
  const double ds = dt_s * t.mu * u.v_m_per_s;
  // d(heading_mid)/d(omega) = dt nu / 2.
  const double dmid_domega = 0.5 * dt_s * t.nu;
  jacobians->wrt_state << 1, 0, -ds * sn,  //
      0, 1, ds * c,                        //
      0, 0, 1;
  jacobians->wrt_control << dt_s * t.mu * c, -ds * sn * dmid_domega,  //
      dt_s * t.mu * sn, ds * c * dmid_domega,                         //
      0, dt_s * t.nu;
  return next;
}

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

}  // namespace fedec::robot::nav
