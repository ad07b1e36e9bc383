// The decentralised robust adaptive formation controller of Ghommam, Saad and Mnif (ICRA 2010),
// as stated in ../shared/design/control-law.md section 3, with the bounded virtual control of
// section 5 for the sampled-data firmware.
//
// One call computes, for one vessel, from its own state, its reference and its neighbour table:
// tau_i, Theta_hat_i_dot, and diagnostics. The same code serves the continuous-time reproduction
// (the ODE's right-hand side) and the firmware's fixed-rate step (SampledFormationController).
// Pure: fixed-size Eigen, no heap, noexcept. Bad input yields fault bits and a zero output.
#pragma once

#include <cstdint>

#include "firmware/control/formation_potential.hpp"
#include "firmware/control/neighbour_table.hpp"
#include "firmware/control/reference.hpp"
#include "model/actuators.hpp"
#include "model/cybership_model.hpp"

namespace flotilla {

enum class SigmaForm {
  kBody,      // sigma = z2 + delta J^T Psi (default; makes V2 decrease for any heading)
  kFaithful,  // sigma = z2 + delta Psi, as printed in the paper
};

enum class VirtualControl {
  kUnbounded,  // alpha_1 = J^T (eta_d_dot - K1 Psi), the paper's continuous-time law
  kBounded,    // alpha_1 = J^T (eta_d_dot - s(Psi)), s = v_max .* tanh(K1 Psi ./ v_max)
};

struct ControllerGains {
  Vector3 k1_per_s = Vector3::Constant(25.0);
  Vector3 w_n_s_per_m = Vector3::Constant(50.0);
  Vector3 k_sigma_n = Vector3::Constant(0.5);
  ParameterVector gamma = ParameterVector::Constant(10.0);  // adaptation gains, per parameter
  double delta_per_s = 1.0;
};

// g(t) = min(e^(alpha t), cap) |chi|^2 / (4 eps), cap = +inf when cap_enabled is false.
struct RobustTermSpec {
  bool enabled = true;
  double epsilon_w = 1.0;
  double alpha_per_s = 0.01;
  bool cap_enabled = true;
  double gain_cap = 1e3;
  Vector3 chi_n = Vector3(5.5, 5.5, 0.0);
};

// Inputs beyond these are physically impossible for the vessel and raise a fault.
struct InputLimits {
  double max_speed_mps = 200.0;
  double max_yaw_rate_radps = 100.0;
  double max_abs_position_m = 1e6;
  double min_separation_m = 1e-3;  // below: contact; the potential is evaluated at this distance
};

// How the sampled-data law keeps its adaptation from winding up (control-law.md section 6).
//  - Projection onto the ball |Theta_hat| <= theta_hat_max_norm (Ioannou and Sun, Robust Adaptive
//    Control, 1996, section 8.5.2; here the discrete form: after each Euler step the estimate is
//    scaled back onto the ball), so that no fault, however long, can drive it without bound.
//  - Conditional integration: no adaptation on a step whose tau the firmware had to saturate
//    (the error it sees is then partly the thrusters' shortfall, not a model error).
struct AdaptationSpec {
  double theta_hat_max_norm = 0.0;  // 0: no projection
  bool freeze_when_saturated = false;
};

// Re-entry (start, restart, leaving failsafe): the law is handed a reference shaped from where
// the vessel is, so that Psi and Psi_dot start at zero and reach the true reference smoothly.
// Per axis a (x, y, heading):
//   eta_r,a(t) = eta_d,a(t) + c0_a h(s / T0_a) + c1_a T1_a p(s / T1_a),  s = t - t0
//   h(x) = 1 - (10 x^3 - 15 x^4 + 6 x^5),  p(x) = x (1 - x)^3 (1 + 3 x)   (0 for x >= 1)
// with c0 = Psi(t0), c1 = Psi_dot(t0): h(0) = 1, p'(0) = 1 and h'(0) = h''(0) = p(0) = p''(0) = 0
// cancel Psi and Psi_dot at t0; both vanish with their first two derivatives at x = 1. The
// durations keep the ramp's own speed and acceleration within bounds (max |h'| = 1.875,
// max |h''| = 5.774, max |p''| = 3.95): T0 >= 1.875 |c0| / v, T0 >= sqrt(5.774 |c0| / a),
// T1 >= 3.95 |c1| / a, each clamped to [min_duration_s, max_duration_s]. The thrust this asks
// stays a few newtons, inside the actuator limits, however far the vessel is from its slot.
struct ReentrySpec {
  bool enabled = false;
  double max_speed_mps = 0.5;
  double max_accel_mps2 = 0.2;
  double max_yaw_rate_radps = 0.5;
  double max_yaw_accel_radps2 = 0.5;
  double min_duration_s = 1.0;
  double max_duration_s = 20.0;
};

// The two durations of each axis of a re-entry ramp (ReentrySpec).
struct ReentryRamp {
  double start_s = 0.0;
  Vector3 c0 = Vector3::Zero();
  Vector3 c1 = Vector3::Zero();
  Vector3 position_duration_s = Vector3::Zero();  // T0 per axis
  Vector3 velocity_duration_s = Vector3::Zero();  // T1 per axis
  bool active = false;
  double end_s() const noexcept;
  // The reference shaped at t_s (unchanged once every axis's ramp is over).
  ReferenceState shape(const ReferenceState& reference, double t_s) const noexcept;
};
ReentryRamp make_reentry_ramp(const ReentrySpec& spec, double start_s, const Vector3& c0, const Vector3& c1) noexcept;

struct ControllerConfig {
  ControllerGains gains;
  SigmaForm sigma_form = SigmaForm::kBody;
  PotentialSpec potential;
  RobustTermSpec robust;
  VirtualControl virtual_control = VirtualControl::kUnbounded;
  Vector3 virtual_speed_limit = Vector3::Constant(0.5);  // v_max: m/s, m/s, rad/s
  InputLimits limits;
  // A neighbour kept as an obstacle only (NeighbourEntry::obstacle_only) acts through the local
  // potential of this radius: repulsive within it, zero beyond, whatever the formation spacing.
  double obstacle_radius_m = 2.0;
  // The sampled-data law only (SampledFormationController); the continuous-time law ignores them.
  ActuatorLimits output_limits;  // the firmware saturates its tau to these (plant.actuators)
  AdaptationSpec adaptation;
  ReentrySpec reentry;
};

// Fault bits of one controller evaluation.
enum class ControllerFault : std::uint32_t {
  kNone = 0,
  kOwnStateInvalid = 1u << 0,     // non-finite or impossible own eta / nu: zero output
  kReferenceInvalid = 1u << 1,    // non-finite reference: zero output
  kThetaHatInvalid = 1u << 2,     // non-finite parameter estimate: zero output, estimate held
  kNeighbourRejected = 1u << 3,   // a neighbour entry was non-finite, impossible or our own id: skipped
  kContact = 1u << 4,             // a neighbour closer than min_separation_m
  kOutputInvalid = 1u << 5,       // the computed tau was not finite: zero output, estimate held
};

constexpr std::uint32_t fault_bit(ControllerFault fault) noexcept {
  return static_cast<std::uint32_t>(fault);
}

// Faults after which the output is zero thrust and the estimate is held.
inline constexpr std::uint32_t kFatalControllerFaults =
    fault_bit(ControllerFault::kOwnStateInvalid) | fault_bit(ControllerFault::kReferenceInvalid) |
    fault_bit(ControllerFault::kThetaHatInvalid) | fault_bit(ControllerFault::kOutputInvalid);

struct ControllerInput {
  double t_s = 0.0;              // mission time (the robust gain's clock)
  std::int32_t vessel_id = 0;
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  Vector2 offset_m = Vector2::Zero();  // own formation offset l_i
  ReferenceState reference;            // this vessel's eta_di and derivatives
  const NeighbourTable* neighbours = nullptr;  // may be null: no neighbours
};

struct ControllerDiagnostics {
  Vector3 z1 = Vector3::Zero();     // eta - eta_d, heading wrapped
  Vector3 psi = Vector3::Zero();    // Psi_i of eq. (8)
  Vector3 psi_dot = Vector3::Zero();
  Vector3 alpha1 = Vector3::Zero();
  Vector3 alpha1_dot = Vector3::Zero();
  Vector3 sigma = Vector3::Zero();
  double potential_sum = 0.0;       // sum_j U_ob,ij over the neighbours used
  double robust_gain = 0.0;         // g(t)
  int neighbours_used = 0;
  std::uint32_t faults = 0;         // ControllerFault bits
  // The sampled-data law's own (zero from the continuous-time law):
  Vector3 tau_unsaturated_n = Vector3::Zero();  // what the law asked for before saturation
  SaturatedAxes saturated_axes = 0;             // bits of the axes the output saturation clamped
  bool adaptation_frozen = false;               // no adaptation this step (saturated)
  bool theta_hat_projected = false;             // the estimate was scaled back onto its ball
  double reentry_left_s = 0.0;                  // > 0: the reference is still being shaped
};

struct ControllerOutput {
  Vector3 tau_n = Vector3::Zero();
  ParameterVector theta_hat_dot = ParameterVector::Zero();
  ControllerDiagnostics diagnostics;
};

class FormationController {
 public:
  explicit FormationController(const ControllerConfig& config) noexcept : config_(config) {}

  // The continuous-time law: tau and Theta_hat_dot at this instant.
  ControllerOutput compute(const ControllerInput& input, const ParameterVector& theta_hat) const noexcept;

  const ControllerConfig& config() const noexcept { return config_; }

 private:
  ControllerConfig config_;
};

// The firmware's sampled-data law: tau computed once per tick, saturated to the actuator limits
// and held; Theta_hat integrated by forward Euler over the tick, frozen while saturated and
// projected onto its ball; the first step and every step after request_reentry() start a shaped
// reference (ReentrySpec). Holds only its own estimate and its re-entry ramp.
class SampledFormationController {
 public:
  SampledFormationController(const ControllerConfig& config, const ParameterVector& theta_hat_initial) noexcept;

  ControllerOutput step(const ControllerInput& input, double dt_s) noexcept;

  // The next step re-enters (the vessel did not fly the law since its last step: failsafe, hold).
  void request_reentry() noexcept { reentry_requested_ = true; }

  const ParameterVector& theta_hat() const noexcept { return theta_hat_; }
  void set_theta_hat(const ParameterVector& theta_hat) noexcept;
  const FormationController& law() const noexcept { return law_; }
  std::uint64_t reentries() const noexcept { return reentries_; }
  // The reference the law is handed at t_s: `reference` shaped by the re-entry ramps in force.
  ReferenceState shaped_reference(const ReferenceState& reference, double t_s) const noexcept {
    return ramp_.shape(base_.shape(reference, t_s), t_s);
  }

 private:
  bool project_theta_hat() noexcept;

  FormationController law_;
  ParameterVector theta_hat_;
  bool reentry_requested_ = true;  // the first step re-enters
  ReentryRamp ramp_;
  ReentryRamp base_;  // the ramp a re-entry during it was shaped on top of
  std::uint64_t reentries_ = 0;
};

// The robust term's gain g(t).
double robust_gain(const RobustTermSpec& spec, double t_s) noexcept;

}  // namespace flotilla
