#include "plant/simulation/fleet_plant.hpp"

#include <cmath>

namespace flotilla {

FleetPlant::FleetPlant(const PlantConfig& config)
    : dynamics_(config.vessel_model, config.disturbance),
      bounds_(config.state_bounds),
      step_hz_(config.step_hz),
      substeps_(std::llround(config.step_hz / config.control_rate_hz)),
      final_tick_(std::llround(config.duration_s * config.control_rate_hz)),
      noise_(config.sensor_noise),
      rng_(config.sensor_noise.seed) {
  for (const PlantVesselSpec& spec : config.vessels) {
    PlantVessel v;
    v.id = spec.id;
    v.state = VesselState{spec.initial_pose, spec.initial_velocity};
    v.actuators = ActuatorState(config.actuators);
    vessels_.push_back(v);
  }
}

int FleetPlant::index_of(std::int32_t vessel_id) const {
  for (std::size_t k = 0; k < vessels_.size(); ++k) {
    if (vessels_[k].id == vessel_id) return static_cast<int>(k);
  }
  return -1;
}

void FleetPlant::apply_command(std::size_t index, const Vector3& tau_n, double now_s) {
  PlantVessel& v = vessels_[index];
  v.saturated_axes = v.actuators.command(tau_n);
  if (v.saturated_axes != 0) ++v.commands_saturated;
  v.commanded_tau_n = tau_n;
  v.applied_tau_n = v.actuators.delivered();
  v.last_command_s = now_s;
  v.watchdog_tripped = false;
  ++v.commands_received;
}

void FleetPlant::update_watchdog(double now_s, double timeout_s) {
  for (PlantVessel& v : vessels_) {
    if (!v.watchdog_tripped && now_s - v.last_command_s > timeout_s) {
      v.watchdog_tripped = true;
      v.actuators.cut();
      v.applied_tau_n = Vector3::Zero();
    }
  }
}

void FleetPlant::reset_watchdog_clock(double now_s) {
  for (PlantVessel& v : vessels_) v.last_command_s = now_s;
}

int FleetPlant::lost_count() const {
  int lost = 0;
  for (const PlantVessel& v : vessels_) lost += v.lost != VesselLoss::kNone ? 1 : 0;
  return lost;
}

void FleetPlant::step() {
  const double t_s = time_s();
  const double dt_s = 1.0 / step_hz_;
  for (PlantVessel& v : vessels_) {
    if (v.lost != VesselLoss::kNone) continue;  // held where it was lost
    v.applied_tau_n = v.actuators.step(dt_s);
    const VesselState next = dynamics_.rk4_step(t_s, dt_s, v.state, v.applied_tau_n);
    const VesselLoss loss = check_state_bounds(next, bounds_);
    if (loss == VesselLoss::kNone) {
      v.state = next;
      continue;
    }
    v.lost = loss;
    v.lost_s = t_s + dt_s;
    v.state.nu.setZero();  // the last state within bounds, at rest
    v.actuators.cut();
    v.applied_tau_n.setZero();
  }
  ++step_index_;
}

void FleetPlant::advance_tick() {
  for (long long k = 0; k < substeps_; ++k) step();
}

VesselState FleetPlant::measure(std::size_t index) {
  VesselState measured = vessels_[index].state;
  if (!noise_.enabled()) return measured;
  measured.eta(0) += noise_.position_std_m * normal_(rng_);
  measured.eta(1) += noise_.position_std_m * normal_(rng_);
  measured.eta(2) += noise_.heading_std_rad * normal_(rng_);
  measured.nu(0) += noise_.velocity_std_mps * normal_(rng_);
  measured.nu(1) += noise_.velocity_std_mps * normal_(rng_);
  measured.nu(2) += noise_.yaw_rate_std_radps * normal_(rng_);
  return measured;
}

PlantCheckpoint FleetPlant::checkpoint() const {
  PlantCheckpoint c;
  c.step_index = step_index_;
  for (const PlantVessel& v : vessels_) {
    c.vessel_ids.push_back(v.id);
    c.eta.push_back(v.state.eta);
    c.nu.push_back(v.state.nu);
  }
  return c;
}

void FleetPlant::restore(const PlantCheckpoint& c) {
  step_index_ = c.step_index;
  for (std::size_t i = 0; i < vessels_.size() && i < c.eta.size(); ++i) {
    vessels_[i].state.eta = c.eta[i];
    vessels_[i].state.nu = c.nu[i];
    vessels_[i].commanded_tau_n.setZero();
    vessels_[i].applied_tau_n.setZero();
    vessels_[i].actuators.cut();
  }
}

}  // namespace flotilla
