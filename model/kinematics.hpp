// 3-DOF kinematics of a surface vessel: the rotation J(psi) from body to earth frame, the skew
// matrix S, and angle wrapping. Pure, no heap; sin and cos from model/portable_math (flotilla_model).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "model/portable_math.hpp"

namespace flotilla {

using Vector2 = Eigen::Matrix<double, 2, 1>;
using Vector3 = Eigen::Matrix<double, 3, 1>;
using Matrix3 = Eigen::Matrix<double, 3, 3>;

// Pose [x_m, y_m, psi_rad] in the earth frame, velocity [u_mps, v_mps, r_radps] in the body frame.
using Pose = Vector3;
using BodyVelocity = Vector3;

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
inline double wrap_angle_rad(double angle_rad) noexcept {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

// J(psi): body-frame velocity to earth-frame rates, eta_dot = J(psi) nu.
inline Matrix3 rotation_body_to_earth(double heading_rad) noexcept {
  const double c = pmath::cos(heading_rad);
  const double s = pmath::sin(heading_rad);
  Matrix3 j;
  j << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return j;
}

// S such that d/dt J^T(psi) = -r S J^T(psi).
inline Matrix3 skew_yaw() noexcept {
  Matrix3 s;
  s << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  return s;
}

}  // namespace flotilla
