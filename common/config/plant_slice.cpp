#include "common/config/plant_slice.hpp"

namespace flotilla {

namespace {

// Real time: Fast DDS's threads (created with the participant) run at the comms priority, below
// the loop, so that a vessel's command is taken in without delay. Lockstep runs flat out: there,
// it would only starve the shore side. The loop thread is raised in both clocks.
PlantRealtime realtime_requests(const RealtimeSpec& spec, bool lockstep) {
  PlantRealtime out;
  out.comms = rt::RealtimeRequest{false, lockstep ? 0 : spec.comms_fifo_priority, lockstep ? -1 : spec.comms_cpu, 0};
  out.loop = rt::RealtimeRequest{spec.lock_memory, spec.fifo_priority, spec.cpu,
                                 static_cast<std::size_t>(spec.prefault_stack_kib * 1024.0), spec.lock_all_pages};
  return out;
}

bool touches_plant(const FaultSpec& f) {
  for (std::int32_t other = 0; other < kFaultEndpointCount; ++other) {
    if (f.links.contains(kFaultEndpointPlant, other) || f.links.contains(other, kFaultEndpointPlant)) return true;
  }
  return false;
}

// The entries the plant acts on (plant_config.hpp), in file order.
bool plant_applies(const FaultSpec& f) {
  switch (fault_class(f.kind)) {
    case FaultClass::kSensorActuator: return true;
    case FaultClass::kNetwork: return touches_plant(f);
    case FaultClass::kProcess: return f.kind == FaultKind::kStopGateway;
  }
  return false;
}

}  // namespace

PlantConfig plant_config(const Scenario& s, ClockMode clock) {
  PlantConfig c;
  for (const VesselSpec& v : s.vessels) c.vessels.push_back(PlantVesselSpec{v.id, v.initial_pose, v.initial_velocity});
  c.vessel_model = s.vessel_model;
  c.disturbance = s.disturbance;
  c.step_hz = s.plant.step_hz;
  c.actuator_watchdog_ms = s.plant.actuator_watchdog_ms;
  const SensorNoiseSpec& n = s.plant.sensor_noise;
  c.sensor_noise = PlantSensorNoise{n.seed, n.position_std_m, n.heading_std_rad, n.velocity_std_mps, n.yaw_rate_std_radps};
  c.actuators = s.plant.actuators;
  c.state_bounds = s.plant.state_bounds;
  c.lockstep = clock == ClockMode::kLockstep;
  c.realtime = realtime_requests(s.plant.realtime, c.lockstep);
  c.control_rate_hz = s.firmware.control_rate_hz;
  c.duration_s = s.duration_s;
  c.dds.domain_id = s.fleet.domain_id;
  c.dds.transport = s.fleet.transport;
  c.dds.security_dir = s.fleet.security ? s.fleet.keys_dir : std::string();
  c.dds.network_namespaces = s.fleet.network == "namespaces";
  c.dds.discovery_server = s.fleet.discovery == "server";
  c.dds.vessels_per_host = s.fleet.vessels_per_host;
  c.dds.lockstep_timeout_ms = s.fleet.lockstep_timeout_ms;
  c.dds.fault_seed = s.fleet.fault_seed;
  for (const FaultSpec& f : s.faults) {
    if (fault_class(f.kind) == FaultClass::kNetwork) c.dds.run_has_network_faults = true;
    if (plant_applies(f)) c.faults.faults[c.faults.count++] = f;
  }
  return c;
}

}  // namespace flotilla
