// One vessel's rigid-body dynamics with its disturbance, as the plant integrates it:
//   eta_dot = J(psi) nu,   M nu_dot = tau + tau_d(psi, t) - C(nu) nu - D(nu) nu.
// A fixed-step RK4 integrator with tau held over the step (zero-order hold). Pure, no heap.
#pragma once

#include "model/cybership_model.hpp"
#include "model/disturbance.hpp"

namespace flotilla {

struct VesselState {
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
};

// Physical bounds of a vessel's state: the plant records a vessel that would leave them as lost
// (plant.state_bounds). Far beyond what CyberShip II reaches under its actuator limits.
struct StateBounds {
  double max_speed_mps = 10.0;
  double max_yaw_rate_radps = 10.0;
  double max_abs_position_m = 1e5;
};

// Why the plant lost a vessel (PlantTruth.lost_cause).
enum class VesselLoss : std::uint8_t { kNone = 0, kNonFinite = 1, kSpeed = 2, kYawRate = 3, kPosition = 4 };
const char* vessel_loss_name(VesselLoss cause) noexcept;  // "unknown" for a value beyond kPosition

// The check after every plant step: beyond the bounds (or non-finite) a vessel is lost.
VesselLoss check_state_bounds(const VesselState& state, const StateBounds& bounds) noexcept;

struct VesselStateRate {
  Vector3 eta_dot = Vector3::Zero();
  Vector3 nu_dot = Vector3::Zero();
};

class VesselDynamics {
 public:
  VesselDynamics(const VesselParameters& parameters, const DisturbanceSpec& disturbance) noexcept;

  VesselStateRate derivative(double t_s, const VesselState& state, const Vector3& tau_n) const noexcept;

  // The same, given the disturbance's earth-frame force f_x at that instant.
  VesselStateRate derivative_with_force(const VesselState& state, const Vector3& tau_n,
                                        double earth_force_x_n) const noexcept;

  // One classical RK4 step of length dt_s from t_s, tau held constant.
  VesselState rk4_step(double t_s, double dt_s, const VesselState& state,
                       const Vector3& tau_n) const noexcept;

  const VesselParameters& parameters() const noexcept { return parameters_; }
  const Matrix3& mass() const noexcept { return mass_; }
  const DisturbanceSpec& disturbance() const noexcept { return disturbance_; }

 private:
  VesselParameters parameters_;
  DisturbanceSpec disturbance_;
  Matrix3 mass_;
  Matrix3 mass_inverse_;
};

}  // namespace flotilla
