// The sensor and actuator faults of a scenario's timeline, as the plant applies them to one
// vessel at mission time t: its SensorState dropped, frozen at the value of the fault's start,
// biased or noisier; one thrust axis lost or limited. Pure, no DDS, no heap per call.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "harness/fault_timeline.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {

class SensorActuatorFaults {
 public:
  SensorActuatorFaults(const FaultTimeline& timeline, double duration_s, std::uint64_t seed);

  // True if vessel `vessel_id`'s sample at t_s must not be sent (sensor_dropout).
  bool dropped(std::int32_t vessel_id, double t_s) const;
  // The sample to send in place of `measured`: frozen (the measurement of the freeze's start),
  // biased, with burst noise added.
  VesselState corrupt(std::int32_t vessel_id, double t_s, const VesselState& measured);
  // The thrust the drive delivers for `tau_n` (thruster_lost: the axis is 0; thruster_limit:
  // clamped to +-max_abs).
  Vector3 deliver(std::int32_t vessel_id, double t_s, const Vector3& tau_n) const;

 private:
  bool active(const FaultSpec& f, std::int32_t vessel_id, double t_s) const;

  const FaultTimeline& timeline_;
  double duration_s_;
  std::array<bool, kMaxFaults> frozen_taken_{};
  std::array<VesselState, kMaxFaults> frozen_{};
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace flotilla
