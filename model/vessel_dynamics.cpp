#include "model/vessel_dynamics.hpp"

#include <Eigen/LU>
#include <cmath>

#include "model/portable_math.hpp"

namespace flotilla {

VesselDynamics::VesselDynamics(const VesselParameters& parameters,
                               const DisturbanceSpec& disturbance) noexcept
    : parameters_(parameters),
      disturbance_(disturbance),
      mass_(mass_matrix(parameters)),
      mass_inverse_(mass_.inverse()) {}

VesselStateRate VesselDynamics::derivative(double t_s, const VesselState& state,
                                           const Vector3& tau_n) const noexcept {
  return derivative_with_force(state, tau_n, disturbance_earth_force_x_n(disturbance_, t_s));
}

VesselStateRate VesselDynamics::derivative_with_force(const VesselState& state, const Vector3& tau_n,
                                                      double earth_force_x_n) const noexcept {
  // J(psi) nu and J^T(psi) [f_x, 0, 0] from one sine and cosine of the heading.
  const double c = pmath::cos(state.eta(2));
  const double s = pmath::sin(state.eta(2));
  const BodyVelocity& nu = state.nu;
  VesselStateRate rate;
  rate.eta_dot = Vector3(c * nu(0) - s * nu(1), s * nu(0) + c * nu(1), nu(2));
  const Vector3 force_n = tau_n + Vector3(c * earth_force_x_n, -s * earth_force_x_n, 0.0);
  rate.nu_dot = body_acceleration(parameters_, mass_inverse_, nu, force_n);
  return rate;
}

VesselState VesselDynamics::rk4_step(double t_s, double dt_s, const VesselState& state,
                                     const Vector3& tau_n) const noexcept {
  auto advance = [](const VesselState& base, const VesselStateRate& rate, double h) {
    VesselState next;
    next.eta = base.eta + h * rate.eta_dot;
    next.nu = base.nu + h * rate.nu_dot;
    return next;
  };
  const double half = 0.5 * dt_s;
  const double force_start = disturbance_earth_force_x_n(disturbance_, t_s);
  const double force_middle = disturbance_earth_force_x_n(disturbance_, t_s + half);
  const double force_end = disturbance_earth_force_x_n(disturbance_, t_s + dt_s);
  const VesselStateRate k1 = derivative_with_force(state, tau_n, force_start);
  const VesselStateRate k2 = derivative_with_force(advance(state, k1, half), tau_n, force_middle);
  const VesselStateRate k3 = derivative_with_force(advance(state, k2, half), tau_n, force_middle);
  const VesselStateRate k4 = derivative_with_force(advance(state, k3, dt_s), tau_n, force_end);
  VesselState next;
  next.eta = state.eta + (dt_s / 6.0) * (k1.eta_dot + 2.0 * k2.eta_dot + 2.0 * k3.eta_dot + k4.eta_dot);
  next.nu = state.nu + (dt_s / 6.0) * (k1.nu_dot + 2.0 * k2.nu_dot + 2.0 * k3.nu_dot + k4.nu_dot);
  return next;
}

const char* vessel_loss_name(VesselLoss cause) noexcept {
  switch (cause) {
    case VesselLoss::kNone: return "none";
    case VesselLoss::kNonFinite: return "non-finite state";
    case VesselLoss::kSpeed: return "speed beyond bounds";
    case VesselLoss::kYawRate: return "yaw rate beyond bounds";
    case VesselLoss::kPosition: return "position beyond bounds";
  }
  return "unknown";
}

VesselLoss check_state_bounds(const VesselState& s, const StateBounds& bounds) noexcept {
  if (!s.eta.allFinite() || !s.nu.allFinite()) return VesselLoss::kNonFinite;
  if (pmath::hypot(s.nu(0), s.nu(1)) > bounds.max_speed_mps) return VesselLoss::kSpeed;
  if (std::abs(s.nu(2)) > bounds.max_yaw_rate_radps) return VesselLoss::kYawRate;
  if (std::abs(s.eta(0)) > bounds.max_abs_position_m || std::abs(s.eta(1)) > bounds.max_abs_position_m)
    return VesselLoss::kPosition;
  return VesselLoss::kNone;
}

}  // namespace flotilla
