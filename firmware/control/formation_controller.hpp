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
#include "plant/model/cybership_model.hpp"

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

// The firmware's sampled-data law: tau computed once per tick and held; Theta_hat integrated by
// forward Euler over the tick. Holds only its own estimate.
class SampledFormationController {
 public:
  SampledFormationController(const ControllerConfig& config, const ParameterVector& theta_hat_initial) noexcept
      : law_(config), theta_hat_(theta_hat_initial) {}

  ControllerOutput step(const ControllerInput& input, double dt_s) noexcept;

  const ParameterVector& theta_hat() const noexcept { return theta_hat_; }
  void set_theta_hat(const ParameterVector& theta_hat) noexcept { theta_hat_ = theta_hat; }
  const FormationController& law() const noexcept { return law_; }

 private:
  FormationController law_;
  ParameterVector theta_hat_;
};

// The robust term's gain g(t).
double robust_gain(const RobustTermSpec& spec, double t_s) noexcept;

}  // namespace flotilla
