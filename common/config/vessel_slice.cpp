#include "common/config/vessel_slice.hpp"

#include <cmath>

namespace flotilla {

Neighbourhood scenario_neighbourhood(const Scenario& s) {
  const PotentialSpec& potential = s.firmware.controller.potential;
  const bool limited = potential.kind == PotentialKind::kLocal && s.fleet.neighbourhood == "sensing";
  return neighbourhood_for(limited ? potential.sensing_radius_m : 0.0, s.fleet.obstacle_radius_m,
                           s.fleet.neighbourhood_margin_m);
}

namespace {

std::int64_t ms_to_ns(double ms) { return std::llround(ms * 1e6); }

ExecutiveConfig executive_config(const Scenario& s, std::int32_t vessel_id) {
  ExecutiveConfig config;
  config.vessel_id = vessel_id;
  config.controller = s.firmware.controller;
  config.controller.obstacle_radius_m = s.fleet.obstacle_radius_m;
  config.theta_hat_initial = s.theta_hat_initial;
  config.control_period_s = control_period_s(s);
  config.sensor_timeout_ns = ms_to_ns(s.fleet.sensor_timeout_ms);
  config.nav_timeout_ns = ms_to_ns(s.fleet.nav_timeout_ms);
  config.neighbour_predict_ns = ms_to_ns(s.fleet.neighbour_predict_ms);
  config.neighbour_forget_ns = std::llround(s.fleet.neighbour_forget_s * 1e9);
  config.neighbourhood = scenario_neighbourhood(s);
  config.hold_last_command = s.fleet.sensor_stale_action == "hold_last_command";
  config.hold_last_command_ns = ms_to_ns(s.fleet.hold_last_command_ms);
  config.sensor_recovery_ns = ms_to_ns(s.fleet.sensor_recovery_ms);
  config.nav_recovery_ns = ms_to_ns(s.fleet.nav_recovery_ms);
  config.checkpoint_max_age_s = s.firmware.checkpoint_max_age_s;
  return config;
}

VesselLoopConfig loop_config(const Scenario& s, std::int32_t vessel_id, bool lockstep) {
  const RealtimeSpec& rt_spec = s.firmware.realtime;
  VesselLoopConfig loop;
  loop.period_ns = std::llround(control_period_s(s) * 1e9);
  loop.lockstep = lockstep;
  loop.phase_lock = s.fleet.phase_lock;
  loop.phase_lead_ns = ms_to_ns(s.fleet.phase_lock_lead_ms + static_cast<double>(vessel_id - 1) * s.fleet.phase_lock_stagger_ms);
  loop.max_sample_wait_ns = ms_to_ns(s.fleet.max_sample_wait_ms);
  loop.realtime.lock_memory = rt_spec.lock_memory;
  loop.realtime.lock_all_pages = rt_spec.lock_all_pages;
  loop.realtime.fifo_priority = rt_spec.fifo_priority;
  loop.realtime.cpu = rt_spec.cpu;
  loop.realtime.prefault_stack_bytes = static_cast<std::size_t>(rt_spec.prefault_stack_kib * 1024.0);
  // Lockstep runs flat out: there, real-time comms would only starve the shore side.
  loop.comms_realtime = rt::RealtimeRequest{false, lockstep ? 0 : rt_spec.comms_fifo_priority, lockstep ? -1 : rt_spec.comms_cpu, 0};
  loop.warmup_cycles = static_cast<std::uint64_t>(rt_spec.warmup_cycles);
  return loop;
}

}  // namespace

VesselConfig vessel_config(const Scenario& s, std::int32_t vessel_id, ClockMode clock) {
  const bool lockstep = clock == ClockMode::kLockstep;
  VesselConfig config;
  config.executive = executive_config(s, vessel_id);
  config.loop = loop_config(s, vessel_id, lockstep);
  VesselCommsConfig& comms = config.comms;
  comms.vessel_id = vessel_id;
  comms.domain_id = s.fleet.domain_id;
  comms.transport = s.fleet.transport;
  comms.security_dir = s.fleet.security ? s.fleet.keys_dir : std::string();
  comms.network_namespaces = s.fleet.network == "namespaces";
  comms.discovery_server = s.fleet.discovery == "server";
  comms.vessels_per_host = s.fleet.vessels_per_host;
  comms.fleet_vessel_count = s.vessels.size();
  comms.neighbourhood = scenario_neighbourhood(s);
  comms.lockstep = lockstep;
  comms.telemetry_rate_hz = s.fleet.telemetry_rate_hz;
  comms.warmup_cycles = config.loop.warmup_cycles;
  comms.limits.control_period_s = control_period_s(s);
  comms.checkpoint_on_transmit_thread = s.firmware.durable_writes == "transmit_thread";
  return config;
}

}  // namespace flotilla
