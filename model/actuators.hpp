// A vessel's thrusters as the plant applies them and the firmware knows them: per-axis limits
// (N, N, N m) and an optional rate limit (N/s, N/s, N m/s) on what is delivered. Pure, no heap.
//
// The continuous-time reproduction of the paper keeps unbounded actuators (enabled = false): the
// paper assumes every commanded tau is delivered. The firmware and the plant use the limits of
// plant.actuators (configs/paper.yaml, chosen by measurement: plant/README.md).
#pragma once

#include <cstdint>

#include "model/kinematics.hpp"

namespace flotilla {

struct ActuatorLimits {
  bool enabled = false;                             // false: unbounded
  Vector3 max_abs = Vector3(20.0, 20.0, 5.0);       // surge N, sway N, yaw N m
  Vector3 max_rate_per_s = Vector3::Zero();         // per axis, per second; 0: no rate limit on that axis
};

// Bits of the axes that a saturation clamped: 1 surge, 2 sway, 4 yaw.
using SaturatedAxes = std::uint8_t;

// tau clamped to +-max_abs per axis (unchanged when the limits are disabled); the clamped axes
// in `clamped`. A non-finite tau gives zero thrust (and all three bits).
Vector3 saturate(const ActuatorLimits& limits, const Vector3& tau, SaturatedAxes& clamped) noexcept;

// What one vessel's thrusters deliver: the commanded tau, saturated, reached at most at the
// rate limit. step() advances it by one plant step and returns the delivered tau.
class ActuatorState {
 public:
  explicit ActuatorState(const ActuatorLimits& limits = ActuatorLimits{}) noexcept : limits_(limits) {}

  // A new command (delivered at once on the axes without a rate limit); returns the axes its
  // saturation clamped.
  SaturatedAxes command(const Vector3& tau_n) noexcept;
  // The delivered thrust after dt_s more (rate limited towards the saturated command).
  const Vector3& step(double dt_s) noexcept;
  // Thrust off at once (watchdog, restart): commanded and delivered zero.
  void cut() noexcept;

  const Vector3& commanded() const noexcept { return commanded_; }
  const Vector3& target() const noexcept { return target_; }
  const Vector3& delivered() const noexcept { return delivered_; }
  const ActuatorLimits& limits() const noexcept { return limits_; }

 private:
  ActuatorLimits limits_;
  Vector3 commanded_ = Vector3::Zero();  // as asked
  Vector3 target_ = Vector3::Zero();     // saturated
  Vector3 delivered_ = Vector3::Zero();  // rate limited
};

}  // namespace flotilla
