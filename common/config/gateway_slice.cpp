#include "common/config/gateway_slice.hpp"

#include <cstddef>

#include "common/config/vessel_slice.hpp"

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

std::vector<int> expected_neighbours_at_start(const Scenario& scenario) {
  const Neighbourhood neighbourhood = scenario_neighbourhood(scenario);
  const std::size_t n = scenario.vessels.size();
  std::vector<int> expected(n, static_cast<int>(n) - 1);
  if (!neighbourhood.limited()) return expected;
  for (std::size_t i = 0; i < n; ++i) {
    expected[i] = 0;
    const Pose& own = scenario.vessels[i].initial_pose;
    for (std::size_t j = 0; j < n; ++j) {
      const Pose& other = scenario.vessels[j].initial_pose;
      if (j != i && Neighbourhood::within(other(0) - own(0), other(1) - own(1), neighbourhood.filter_radius_m())) ++expected[i];
    }
  }
  return expected;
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
  config.expected_neighbours = expected_neighbours_at_start(scenario);

  config.fleet.domain_id = scenario.fleet.domain_id;
  config.fleet.transport = scenario.fleet.transport;
  config.fleet.security_dir = scenario.fleet.security ? scenario.fleet.keys_dir : std::string();
  config.fleet.network_namespaces = scenario.fleet.network == "namespaces";
  config.fleet.discovery_server = scenario.fleet.discovery == "server";
  config.fleet.vessels_per_host = scenario.fleet.vessels_per_host;
  config.fleet.startup_timeout_s = scenario.fleet.startup_timeout_s;
  config.fleet.lockstep_timeout_ms = scenario.fleet.lockstep_timeout_ms;

  for (const FaultSpec& f : scenario.faults) {
    if (fault_class(f.kind) == FaultClass::kNetwork) config.faults.run_has_network_faults = true;
  }
  config.faults.timeline = gateway_fault_timeline(scenario.faults);
  config.faults.seed = scenario.fleet.fault_seed;
  config.shore = scenario.shore;
  for (const FaultSpec& f : scenario.faults) {
    const bool plant = f.kind == FaultKind::kKillPlant || f.kind == FaultKind::kFreezePlant;
    const std::string target = f.vessel > 0 ? "vessel " + std::to_string(f.vessel)
                               : fault_class(f.kind) == FaultClass::kNetwork ? std::to_string(f.links.count()) + " links"
                               : plant                                       ? std::string("the plant")
                                                                             : std::string("the gateway");
    config.fault_windows.push_back({fault_kind_name(f.kind), f.start_s, f.effective_end_s(scenario.duration_s), target});
  }
  return config;
}

}  // namespace flotilla
