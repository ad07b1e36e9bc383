#include "common/config/gateway_slice.hpp"

#include <cstddef>

namespace flotilla {

FaultTimeline gateway_fault_timeline(const FaultTimeline& timeline) {
  FaultTimeline out;
  for (const FaultSpec& f : timeline) {
    if (fault_class(f.kind) == FaultClass::kNetwork) {
      FaultSpec own = f;
      own.links = LinkSet{};
      own.links.destinations_of[static_cast<std::size_t>(kFaultEndpointGateway)] =
          f.links.destinations_of[static_cast<std::size_t>(kFaultEndpointGateway)];
      if (!own.links.empty()) out.faults[out.count++] = own;
    } else if (f.kind == FaultKind::kStopGateway) {
      out.faults[out.count++] = f;
    }
  }
  return out;
}

gateway::GatewayConfig gateway_config(const Scenario& scenario, ClockMode clock) {
  gateway::GatewayConfig config;
  config.scenario_name = scenario.name;
  config.scenario_file = scenario.source_path;
  config.lockstep = clock == ClockMode::kLockstep;

  config.duration_s = scenario.duration_s;
  config.sample_period_s = scenario.sample_period_s;
  config.control_rate_hz = scenario.firmware.control_rate_hz;
  config.vessel_count = static_cast<int>(scenario.vessels.size());
  config.reference = scenario.reference;
  config.formation = scenario.formation;
  config.fleet_checks = scenario.fleet_checks;

  config.fleet.domain_id = scenario.fleet.domain_id;
  config.fleet.transport = scenario.fleet.transport;
  config.fleet.security_dir = scenario.fleet.security ? scenario.fleet.keys_dir : std::string();
  config.fleet.network_namespaces = scenario.fleet.network == "namespaces";
  config.fleet.startup_timeout_s = scenario.fleet.startup_timeout_s;
  config.fleet.lockstep_timeout_ms = scenario.fleet.lockstep_timeout_ms;

  for (const FaultSpec& f : scenario.faults) {
    if (fault_class(f.kind) == FaultClass::kNetwork) config.faults.run_has_network_faults = true;
  }
  config.faults.timeline = gateway_fault_timeline(scenario.faults);
  config.faults.seed = scenario.fleet.fault_seed;
  return config;
}

}  // namespace flotilla
