// Kinodynamics: the planar mu/nu model of WayFAST that the planner predicts with.
//
//   x' = mu v cos(psi),   y' = mu v sin(psi),   psi' = nu omega
//
// State (x, y, psi) is the robot's position in metres and heading in radians in the local
// ENU frame (x east, y north, psi counter-clockwise from east); the control (v, omega) is
// the commanded forward speed and yaw rate; mu, nu in [0, 1] are the traction coefficients
// (1 = the robot moves as commanded, 0 = it does not move or turn at all).
//
// Discretisation: one step of the explicit midpoint rule (RK2) with the control held
// constant over dt,
//   psi_m = psi + dt nu omega / 2,
//   x+ = x + dt mu v cos(psi_m),  y+ = y + dt mu v sin(psi_m),  psi+ = psi + dt nu omega.
// For a constant control the exact solution moves along the chord whose direction is
// exactly psi_m, with length dt mu v sinc(dt nu omega / 2); the midpoint step differs from it
// only by that sinc factor, a relative step-length error of (dt nu omega)^2 / 24: 4e-4 at
// dt = 0.1 s and omega = 1 rad/s, i.e. 0.4 mm per 1 m step. The heading is exact.
//
// Thread-safety: pure functions.
#ifndef FEDEC_ROBOT_NAV_KINODYNAMICS_H_
#define FEDEC_ROBOT_NAV_KINODYNAMICS_H_

#include "Eigen/Core"

namespace fedec::robot::nav {

struct State {
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;
};

struct Control {
  double v_m_per_s = 0;
  double omega_rad_per_s = 0;
};

// Traction coefficients of the ground under the robot (WayFAST's labels).
struct Traction {
  double mu = 1;
  double nu = 1;
};

// d(next state)/d(state) and d(next state)/d(control) of one step, rows (x, y, psi),
// control columns (v, omega).
struct StepJacobians {
  Eigen::Matrix3d wrt_state;
  Eigen::Matrix<double, 3, 2> wrt_control;
};

// The continuous-time derivative (x', y', psi').
Eigen::Vector3d StateDerivative(const State& s, const Control& u, const Traction& t);

// One midpoint step of length dt_s. REQUIRES: dt_s > 0.
State Step(const State& s, const Control& u, const Traction& t, double dt_s);

// The same step, also writing its Jacobians to *jacobians (not null).
State StepWithJacobians(const State& s, const Control& u, const Traction& t, double dt_s,
                        StepJacobians* jacobians);

// Wraps an angle into (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_KINODYNAMICS_H_
