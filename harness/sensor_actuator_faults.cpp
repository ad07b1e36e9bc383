#include "harness/sensor_actuator_faults.hpp"

#include <algorithm>

namespace flotilla {

SensorActuatorFaults::SensorActuatorFaults(const FaultTimeline& timeline, double duration_s, std::uint64_t seed)
    : timeline_(timeline), duration_s_(duration_s), rng_(seed ^ 0x5eed5eedULL) {}

bool SensorActuatorFaults::active(const FaultSpec& f, std::int32_t vessel_id, double t_s) const {
  return fault_class(f.kind) == FaultClass::kSensorActuator && f.vessel == vessel_id && f.active_at(t_s, duration_s_);
}

bool SensorActuatorFaults::dropped(std::int32_t vessel_id, double t_s) const {
  for (const FaultSpec& f : timeline_)
    if (f.kind == FaultKind::kSensorDropout && active(f, vessel_id, t_s)) return true;
  return false;
}

VesselState SensorActuatorFaults::corrupt(std::int32_t vessel_id, double t_s, const VesselState& measured) {
  VesselState out = measured;
  for (std::size_t k = 0; k < timeline_.count; ++k) {
    const FaultSpec& f = timeline_[k];
    if (f.kind != FaultKind::kSensorFreeze || !active(f, vessel_id, t_s)) continue;
    if (!frozen_taken_[k]) {
      frozen_[k] = measured;
      frozen_taken_[k] = true;
    }
    out = frozen_[k];
  }
  for (const FaultSpec& f : timeline_) {
    if (!active(f, vessel_id, t_s)) continue;
    if (f.kind == FaultKind::kSensorBias) {
      out.eta(0) += f.bias.x_m;
      out.eta(1) += f.bias.y_m;
      out.eta(2) += f.bias.heading_rad;
    } else if (f.kind == FaultKind::kSensorNoiseBurst) {
      out.eta(0) += f.noise.position_std_m * normal_(rng_);
      out.eta(1) += f.noise.position_std_m * normal_(rng_);
      out.eta(2) += f.noise.heading_std_rad * normal_(rng_);
      out.nu(0) += f.noise.velocity_std_mps * normal_(rng_);
      out.nu(1) += f.noise.velocity_std_mps * normal_(rng_);
      out.nu(2) += f.noise.yaw_rate_std_radps * normal_(rng_);
    }
  }
  return out;
}

Vector3 SensorActuatorFaults::deliver(std::int32_t vessel_id, double t_s, const Vector3& tau_n) const {
  Vector3 out = tau_n;
  for (const FaultSpec& f : timeline_) {
    if (!active(f, vessel_id, t_s)) continue;
    const auto axis = static_cast<int>(f.axis);
    if (f.kind == FaultKind::kThrusterLost) out(axis) = 0.0;
    if (f.kind == FaultKind::kThrusterLimit) out(axis) = std::clamp(out(axis), -f.max_abs_n_or_nm, f.max_abs_n_or_nm);
  }
  return out;
}

}  // namespace flotilla
