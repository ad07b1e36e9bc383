#include "firmware/control/formation_controller.hpp"

#include <algorithm>
#include <cmath>

#include "model/portable_math.hpp"

namespace flotilla {
namespace {

bool all_finite(const Vector3& v) noexcept { return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2)); }
bool all_finite(const Vector2& v) noexcept { return std::isfinite(v(0)) && std::isfinite(v(1)); }

bool state_is_possible(const Pose& eta, const BodyVelocity& nu, const InputLimits& limits) noexcept {
  if (!all_finite(eta) || !all_finite(nu)) return false;
  if (std::abs(eta(0)) > limits.max_abs_position_m || std::abs(eta(1)) > limits.max_abs_position_m) return false;
  if (std::abs(eta(2)) > 1e6) return false;  // heading is unwrapped, but not without bound
  if (pmath::hypot(nu(0), nu(1)) > limits.max_speed_mps) return false;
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
  double growth = pmath::exp(spec.alpha_per_s * t_s);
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
      const double th = pmath::tanh(k1(a) * psi(a) / vmax(a));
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
  const Vector3 tanh_sigma = sigma.unaryExpr([](double v) { return pmath::tanh(v); });
  ControllerOutput out;
  out.tau_n = -cfg.gains.w_n_s_per_m.cwiseProduct(sigma) - cfg.gains.k_sigma_n.cwiseProduct(tanh_sigma) - jt * psi -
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

double ReentryRamp::end_s() const noexcept {
  return active ? start_s + std::max(position_duration_s.maxCoeff(), velocity_duration_s.maxCoeff()) : start_s;
}

ReferenceState ReentryRamp::shape(const ReferenceState& reference, double t_s) const noexcept {
  const double s = t_s - start_s;
  if (!active || s >= end_s() - start_s) return reference;
  ReferenceState out = reference;
  for (int a = 0; a < 3; ++a) {
    const double t0 = position_duration_s(a);
    if (s < t0) {  // h and its derivatives
      const double x = std::max(0.0, s) / t0, x2 = x * x, x3 = x2 * x;
      out.eta_d(a) += c0(a) * (1.0 - x3 * (10.0 - 15.0 * x + 6.0 * x2));
      out.eta_d_dot(a) += c0(a) * (-30.0 * x2 * (1.0 - x) * (1.0 - x)) / t0;
      out.eta_d_ddot(a) += c0(a) * (-60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)) / (t0 * t0);
    }
    const double t1 = velocity_duration_s(a);
    if (s < t1) {  // p = x (1 - x)^3 (1 + 3 x) = x - 6 x^3 + 8 x^4 - 3 x^5 and its derivatives
      const double x = std::max(0.0, s) / t1, x2 = x * x, x3 = x2 * x;
      out.eta_d(a) += c1(a) * t1 * x * (1.0 - 6.0 * x2 + 8.0 * x3 - 3.0 * x2 * x2);
      out.eta_d_dot(a) += c1(a) * (1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x2 * x2);
      out.eta_d_ddot(a) += c1(a) * (-36.0 * x + 96.0 * x2 - 60.0 * x3) / t1;
    }
  }
  return out;
}

ReentryRamp make_reentry_ramp(const ReentrySpec& spec, double start_s, const Vector3& c0, const Vector3& c1) noexcept {
  constexpr double kMaxSlopeH = 1.875, kMaxCurvatureH = 5.774, kMaxCurvatureP = 3.95;
  ReentryRamp ramp;
  ramp.active = true;
  ramp.start_s = start_s;
  ramp.c0 = c0;
  ramp.c1 = c1;
  for (int a = 0; a < 3; ++a) {
    const double speed = a < 2 ? spec.max_speed_mps : spec.max_yaw_rate_radps;
    const double accel = a < 2 ? spec.max_accel_mps2 : spec.max_yaw_accel_radps2;
    const double t0 = std::max(kMaxSlopeH * std::abs(c0(a)) / speed, std::sqrt(kMaxCurvatureH * std::abs(c0(a)) / accel));
    const double t1 = kMaxCurvatureP * std::abs(c1(a)) / accel;
    ramp.position_duration_s(a) = std::clamp(t0, spec.min_duration_s, spec.max_duration_s);
    ramp.velocity_duration_s(a) = std::clamp(t1, spec.min_duration_s, spec.max_duration_s);
  }
  return ramp;
}

SampledFormationController::SampledFormationController(const ControllerConfig& config,
                                                       const ParameterVector& theta_hat_initial) noexcept
    : law_(config), theta_hat_(theta_hat_initial) {
  project_theta_hat();
}

void SampledFormationController::set_theta_hat(const ParameterVector& theta_hat) noexcept {
  theta_hat_ = theta_hat;
  project_theta_hat();
}

bool SampledFormationController::project_theta_hat() noexcept {
  const double max_norm = law_.config().adaptation.theta_hat_max_norm;
  if (max_norm <= 0.0) return false;
  const double norm = theta_hat_.norm();
  if (!(norm > max_norm)) return false;
  theta_hat_ *= max_norm / norm;
  return true;
}

ControllerOutput SampledFormationController::step(const ControllerInput& input, double dt_s) noexcept {
  const ControllerConfig& cfg = law_.config();
  if (reentry_requested_ && cfg.reentry.enabled) {
    // Where the vessel is, as Psi and Psi_dot against its reference: the offsets the shaped one
    // starts with. A re-entry during a ramp (a short failsafe while re-entering) shapes on top of
    // it, from the reference the vessel was following; a third one at once starts afresh from the
    // true one.
    const bool stack = ramp_.active && input.t_s < ramp_.end_s() && !(base_.active && input.t_s < base_.end_s());
    ControllerInput from = input;
    if (stack) from.reference = ramp_.shape(input.reference, input.t_s);
    const ControllerOutput start = law_.compute(from, theta_hat_);
    if ((start.diagnostics.faults & kFatalControllerFaults) == 0) {
      base_ = stack ? ramp_ : ReentryRamp{};
      ramp_ = make_reentry_ramp(cfg.reentry, input.t_s, start.diagnostics.psi, start.diagnostics.psi_dot);
      reentry_requested_ = false;
      ++reentries_;
    }
  } else if (reentry_requested_) {
    reentry_requested_ = false;
  }
  ControllerInput in = input;
  in.reference = shaped_reference(input.reference, input.t_s);
  ControllerOutput out = law_.compute(in, theta_hat_);
  ControllerDiagnostics& diag = out.diagnostics;
  diag.reentry_left_s = std::max(0.0, std::max(ramp_.end_s(), base_.end_s()) - input.t_s);
  if (diag.faults & kFatalControllerFaults) return out;
  diag.tau_unsaturated_n = out.tau_n;
  out.tau_n = saturate(cfg.output_limits, out.tau_n, diag.saturated_axes);
  diag.adaptation_frozen = cfg.adaptation.freeze_when_saturated && diag.saturated_axes != 0;
  if (!diag.adaptation_frozen) theta_hat_ += dt_s * out.theta_hat_dot;
  diag.theta_hat_projected = project_theta_hat();
  return out;
}

}  // namespace flotilla
