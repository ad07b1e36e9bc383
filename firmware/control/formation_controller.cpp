#include "firmware/control/formation_controller.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla {
namespace {

bool all_finite(const Vector3& v) noexcept { return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2)); }
bool all_finite(const Vector2& v) noexcept { return std::isfinite(v(0)) && std::isfinite(v(1)); }

bool state_is_possible(const Pose& eta, const BodyVelocity& nu, const InputLimits& limits) noexcept {
  if (!all_finite(eta) || !all_finite(nu)) return false;
  if (std::abs(eta(0)) > limits.max_abs_position_m || std::abs(eta(1)) > limits.max_abs_position_m) return false;
  if (std::abs(eta(2)) > 1e6) return false;  // heading is unwrapped, but not without bound
  if (std::hypot(nu(0), nu(1)) > limits.max_speed_mps) return false;
  return std::abs(nu(2)) <= limits.max_yaw_rate_radps;
}

bool reference_is_finite(const ReferenceState& ref) noexcept {
  return all_finite(ref.eta_d) && all_finite(ref.eta_d_dot) && all_finite(ref.eta_d_ddot);
}

ControllerOutput zero_output(ControllerDiagnostics diagnostics) noexcept {
  ControllerOutput out;
  out.diagnostics = diagnostics;
  return out;
}

}  // namespace

double robust_gain(const RobustTermSpec& spec, double t_s) noexcept {
  if (!spec.enabled) return 0.0;
  double growth = std::exp(spec.alpha_per_s * t_s);
  if (spec.cap_enabled) growth = std::min(growth, spec.gain_cap);
  return growth * spec.chi_n.squaredNorm() / (4.0 * spec.epsilon_w);
}

ControllerOutput FormationController::compute(const ControllerInput& in,
                                              const ParameterVector& theta_hat) const noexcept {
  const ControllerConfig& cfg = config_;
  ControllerDiagnostics diag;

  if (!state_is_possible(in.eta, in.nu, cfg.limits) || !all_finite(in.offset_m)) {
    diag.faults |= fault_bit(ControllerFault::kOwnStateInvalid);
  }
  if (!reference_is_finite(in.reference) || !std::isfinite(in.t_s)) {
    diag.faults |= fault_bit(ControllerFault::kReferenceInvalid);
  }
  if (!theta_hat.allFinite()) diag.faults |= fault_bit(ControllerFault::kThetaHatInvalid);
  if (diag.faults & kFatalControllerFaults) return zero_output(diag);

  // E = diag(1, 1, 0) by default; the paper's full-eta potential uses E = I.
  const double heading_weight = cfg.potential.include_heading ? 1.0 : 0.0;
  const Matrix3 jt = rotation_body_to_earth(in.eta(2)).transpose();
  const Matrix3 jt_dot_per_r = -skew_yaw() * jt;  // d/dt J^T = r * jt_dot_per_r
  const double r = in.nu(2);
  const Vector3 eta_dot = jt.transpose() * in.nu;
  const ReferenceState& ref = in.reference;

  Vector3 z1 = in.eta - ref.eta_d;
  z1(2) = wrap_angle_rad(z1(2));
  Vector3 psi = z1;                               // eq. (8)
  Vector3 psi_dot = eta_dot - ref.eta_d_dot;

  const double min_u = 0.5 * cfg.limits.min_separation_m * cfg.limits.min_separation_m;
  if (in.neighbours != nullptr) {
    const NeighbourTable& table = *in.neighbours;
    for (int k = 0; k < table.size(); ++k) {
      const NeighbourEntry& nb = table[k];
      if (nb.vessel_id == in.vessel_id || !state_is_possible(nb.eta, nb.nu, cfg.limits) ||
          !all_finite(nb.offset_m)) {
        diag.faults |= fault_bit(ControllerFault::kNeighbourRejected);
        continue;
      }
      Vector3 g(in.eta(0) - nb.eta(0), in.eta(1) - nb.eta(1),
                heading_weight * wrap_angle_rad(in.eta(2) - nb.eta(2)));
      double u = 0.5 * g.squaredNorm();
      if (u < min_u) {
        diag.faults |= fault_bit(ControllerFault::kContact);
        u = min_u;  // keep the repulsion at its largest finite value
      }
      const double desired_u = 0.5 * (in.offset_m - nb.offset_m).squaredNorm();
      const PotentialSpec obstacle{PotentialKind::kLocal, cfg.potential.include_heading, cfg.obstacle_radius_m};
      const PotentialValue pot = evaluate_potential(nb.obstacle_only ? obstacle : cfg.potential, u, desired_u);
      ++diag.neighbours_used;
      const Vector3 neighbour_eta_dot = rotation_body_to_earth(nb.eta(2)) * nb.nu;
      Vector3 relative_rate = eta_dot - neighbour_eta_dot;
      relative_rate(2) *= heading_weight;
      // d/dt (U' g) = U' E (eta_i_dot - eta_j_dot) + U'' g g^T (eta_i_dot - eta_j_dot)
      psi += pot.first * g;
      psi_dot += pot.first * relative_rate + pot.second * g.dot(relative_rate) * g;
      diag.potential_sum += pot.value;
    }
  }

  // Virtual control s(Psi) and its rate.
  const Vector3& k1 = cfg.gains.k1_per_s;
  Vector3 s, s_dot;
  if (cfg.virtual_control == VirtualControl::kBounded) {
    const Vector3& vmax = cfg.virtual_speed_limit;
    for (int a = 0; a < 3; ++a) {
      const double th = std::tanh(k1(a) * psi(a) / vmax(a));
      s(a) = vmax(a) * th;
      s_dot(a) = k1(a) * (1.0 - th * th) * psi_dot(a);
    }
  } else {
    s = k1.cwiseProduct(psi);
    s_dot = k1.cwiseProduct(psi_dot);
  }
  const Vector3 alpha1 = jt * (ref.eta_d_dot - s);                                        // eq. (9)
  const Vector3 alpha1_dot = r * jt_dot_per_r * (ref.eta_d_dot - s) + jt * (ref.eta_d_ddot - s_dot);

  const double delta = cfg.gains.delta_per_s;
  const Vector3 z2 = in.nu - alpha1;
  Vector3 sigma, nu_r_dot;
  if (cfg.sigma_form == SigmaForm::kBody) {
    sigma = z2 + delta * jt * psi;
    nu_r_dot = alpha1_dot - delta * (r * jt_dot_per_r * psi + jt * psi_dot);
  } else {
    sigma = z2 + delta * psi;
    nu_r_dot = alpha1_dot - delta * psi_dot;
  }

  const Regressor phi = -regressor(in.nu, nu_r_dot);
  diag.robust_gain = robust_gain(cfg.robust, in.t_s);
  ControllerOutput out;
  out.tau_n = -cfg.gains.w_n_s_per_m.cwiseProduct(sigma) -
              cfg.gains.k_sigma_n.cwiseProduct(sigma.array().tanh().matrix()) - jt * psi -
              phi * theta_hat - diag.robust_gain * sigma;                                 // eq. (20)
  out.theta_hat_dot = cfg.gains.gamma.cwiseProduct(phi.transpose() * sigma);

  diag.z1 = z1;
  diag.psi = psi;
  diag.psi_dot = psi_dot;
  diag.alpha1 = alpha1;
  diag.alpha1_dot = alpha1_dot;
  diag.sigma = sigma;
  if (!all_finite(out.tau_n) || !out.theta_hat_dot.allFinite()) {
    diag.faults |= fault_bit(ControllerFault::kOutputInvalid);
    return zero_output(diag);
  }
  out.diagnostics = diag;
  return out;
}

ControllerOutput SampledFormationController::step(const ControllerInput& input, double dt_s) noexcept {
  const ControllerOutput out = law_.compute(input, theta_hat_);
  if ((out.diagnostics.faults & kFatalControllerFaults) == 0) theta_hat_ += dt_s * out.theta_hat_dot;
  return out;
}

}  // namespace flotilla
