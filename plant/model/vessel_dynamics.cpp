#include "plant/model/vessel_dynamics.hpp"

#include <Eigen/LU>

namespace flotilla {

VesselDynamics::VesselDynamics(const VesselParameters& parameters,
                               const DisturbanceSpec& disturbance) noexcept
    : parameters_(parameters),
      disturbance_(disturbance),
      mass_(mass_matrix(parameters)),
      mass_inverse_(mass_.inverse()) {}

VesselStateRate VesselDynamics::derivative(double t_s, const VesselState& state,
                                           const Vector3& tau_n) const noexcept {
  VesselStateRate rate;
  rate.eta_dot = rotation_body_to_earth(state.eta(2)) * state.nu;
  const Vector3 force_n = tau_n + disturbance_body_force(disturbance_, t_s, state.eta(2));
  rate.nu_dot = body_acceleration(parameters_, mass_inverse_, state.nu, force_n);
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
  const VesselStateRate k1 = derivative(t_s, state, tau_n);
  const VesselStateRate k2 = derivative(t_s + half, advance(state, k1, half), tau_n);
  const VesselStateRate k3 = derivative(t_s + half, advance(state, k2, half), tau_n);
  const VesselStateRate k4 = derivative(t_s + dt_s, advance(state, k3, dt_s), tau_n);
  VesselState next;
  next.eta = state.eta + (dt_s / 6.0) * (k1.eta_dot + 2.0 * k2.eta_dot + 2.0 * k3.eta_dot + k4.eta_dot);
  next.nu = state.nu + (dt_s / 6.0) * (k1.nu_dot + 2.0 * k2.nu_dot + 2.0 * k3.nu_dot + k4.nu_dot);
  return next;
}

}  // namespace flotilla
