// The 3-DOF vessel model of CyberShip II (Skjetne, Smogeli, Fossen, MIC 25(1), 2004):
//   M nu_dot + C(nu) nu + D(nu) nu = tau + tau_d
// and its linear parametrisation Y(nu, a) Theta = M a + C(nu) nu + D(nu) nu in 19 parameters.
// Pure functions of a plain parameter struct; fixed-size Eigen, no heap.
#pragma once

#include "model/kinematics.hpp"

namespace flotilla {

inline constexpr int kParameterCount = 19;
using ParameterVector = Eigen::Matrix<double, kParameterCount, 1>;
using Regressor = Eigen::Matrix<double, 3, kParameterCount>;

// Hydrodynamic coefficients, SI units (see the config layer for each key's unit).
struct VesselParameters {
  double mass_kg = 23.8;
  double yaw_inertia_kgm2 = 1.76;
  double x_g_m = 0.046;
  // added mass
  double x_udot = -2.0;
  double y_vdot = -10.0;
  double y_rdot = 0.0;
  double n_vdot = 0.0;
  double n_rdot = -1.0;
  // damping, surge
  double x_u = -0.72253;
  double x_absu_u = -1.32742;
  double x_uuu = -5.86643;
  // damping, sway
  double y_v = -0.88965;
  double y_absv_v = -36.47287;
  double y_absr_v = -0.805;
  double y_r = -7.250;
  double y_absv_r = -0.845;
  double y_absr_r = -3.450;
  // damping, yaw
  double n_v = 0.03130;
  double n_absv_v = 3.95645;
  double n_absr_v = 0.130;
  double n_r = -1.900;
  double n_absv_r = 0.080;
  double n_absr_r = -0.750;
};

// Rigid body plus added mass. Y_rdot and N_vdot enter only through m23 = m x_g - Y_rdot, as in
// control-law.md section 1 (the model is written with a symmetric M).
Matrix3 mass_matrix(const VesselParameters& p) noexcept;

// C(nu) nu, the Coriolis and centripetal forces.
Vector3 coriolis_force(const VesselParameters& p, const BodyVelocity& nu) noexcept;

// D(nu) nu, the linear plus quadratic plus cubic damping forces.
Vector3 damping_force(const VesselParameters& p, const BodyVelocity& nu) noexcept;

// The 19 parameters in the order of control-law.md section 1.
ParameterVector parameter_vector(const VesselParameters& p) noexcept;

// Y(nu, a) with Y(nu, a) Theta = M a + C(nu) nu + D(nu) nu.
Regressor regressor(const BodyVelocity& nu, const Vector3& accel) noexcept;

// Body-frame acceleration for a given total body force: nu_dot = M^-1 (tau - C nu - D nu).
Vector3 body_acceleration(const VesselParameters& p, const Matrix3& mass_inverse,
                          const BodyVelocity& nu, const Vector3& force_n) noexcept;

// The kinetic energy 0.5 nu^T M nu.
double kinetic_energy_j(const Matrix3& mass, const BodyVelocity& nu) noexcept;

}  // namespace flotilla
