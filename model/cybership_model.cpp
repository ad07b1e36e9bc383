#include "model/cybership_model.hpp"

#include <cmath>

namespace flotilla {

Matrix3 mass_matrix(const VesselParameters& p) noexcept {
  const double m11 = p.mass_kg - p.x_udot;
  const double m22 = p.mass_kg - p.y_vdot;
  const double m23 = p.mass_kg * p.x_g_m - p.y_rdot;
  const double m33 = p.yaw_inertia_kgm2 - p.n_rdot;
  Matrix3 m;
  m << m11, 0.0, 0.0, 0.0, m22, m23, 0.0, m23, m33;
  return m;
}

Vector3 coriolis_force(const VesselParameters& p, const BodyVelocity& nu) noexcept {
  const double m11 = p.mass_kg - p.x_udot;
  const double m22 = p.mass_kg - p.y_vdot;
  const double m23 = p.mass_kg * p.x_g_m - p.y_rdot;
  const double u = nu(0), v = nu(1), r = nu(2);
  return Vector3(-m22 * v * r - m23 * r * r, m11 * u * r, (m22 - m11) * u * v + m23 * u * r);
}

Vector3 damping_force(const VesselParameters& p, const BodyVelocity& nu) noexcept {
  const double u = nu(0), v = nu(1), r = nu(2);
  const double au = std::abs(u), av = std::abs(v), ar = std::abs(r);
  const double d11 = -p.x_u - p.x_absu_u * au - p.x_uuu * u * u;
  const double d22 = -p.y_v - p.y_absv_v * av - p.y_absr_v * ar;
  const double d23 = -p.y_r - p.y_absv_r * av - p.y_absr_r * ar;
  const double d32 = -p.n_v - p.n_absv_v * av - p.n_absr_v * ar;
  const double d33 = -p.n_r - p.n_absv_r * av - p.n_absr_r * ar;
  return Vector3(d11 * u, d22 * v + d23 * r, d32 * v + d33 * r);
}

ParameterVector parameter_vector(const VesselParameters& p) noexcept {
  ParameterVector theta;
  theta << p.mass_kg - p.x_udot, p.mass_kg - p.y_vdot, p.mass_kg * p.x_g_m - p.y_rdot,
      p.yaw_inertia_kgm2 - p.n_rdot, p.x_u, p.x_absu_u, p.x_uuu, p.y_v, p.y_absv_v, p.y_absr_v,
      p.y_r, p.y_absv_r, p.y_absr_r, p.n_v, p.n_absv_v, p.n_absr_v, p.n_r, p.n_absv_r, p.n_absr_r;
  return theta;
}

Regressor regressor(const BodyVelocity& nu, const Vector3& accel) noexcept {
  const double u = nu(0), v = nu(1), r = nu(2);
  const double au = std::abs(u), av = std::abs(v), ar = std::abs(r);
  Regressor y = Regressor::Zero();
  // surge
  y(0, 0) = accel(0);
  y(0, 1) = -v * r;
  y(0, 2) = -r * r;
  y(0, 4) = -u;
  y(0, 5) = -au * u;
  y(0, 6) = -u * u * u;
  // sway
  y(1, 0) = u * r;
  y(1, 1) = accel(1);
  y(1, 2) = accel(2);
  y(1, 7) = -v;
  y(1, 8) = -av * v;
  y(1, 9) = -ar * v;
  y(1, 10) = -r;
  y(1, 11) = -av * r;
  y(1, 12) = -ar * r;
  // yaw
  y(2, 0) = -u * v;
  y(2, 1) = u * v;
  y(2, 2) = accel(1) + u * r;
  y(2, 3) = accel(2);
  y(2, 13) = -v;
  y(2, 14) = -av * v;
  y(2, 15) = -ar * v;
  y(2, 16) = -r;
  y(2, 17) = -av * r;
  y(2, 18) = -ar * r;
  return y;
}

Vector3 body_acceleration(const VesselParameters& p, const Matrix3& mass_inverse,
                          const BodyVelocity& nu, const Vector3& force_n) noexcept {
  return mass_inverse * (force_n - coriolis_force(p, nu) - damping_force(p, nu));
}

double kinetic_energy_j(const Matrix3& mass, const BodyVelocity& nu) noexcept {
  return 0.5 * nu.dot(mass * nu);
}

}  // namespace flotilla
