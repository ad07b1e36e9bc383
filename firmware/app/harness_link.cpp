#include "firmware/app/harness_link.hpp"

#include "common/config/vessel_slice.hpp"
#include "harness/vessel_harness.hpp"

namespace flotilla {

std::unique_ptr<VesselHarness> link_vessel_harness(const Scenario& scenario, std::int32_t vessel_id, ClockMode clock,
                                                   const std::string& fault_record_path, std::string& /*error*/) {
  VesselHarnessConfig config;
  config.vessel_id = vessel_id;
  config.lockstep = clock == ClockMode::kLockstep;
  config.network_namespaces = scenario.fleet.network == "namespaces";
  config.faults = scenario.faults;
  config.duration_s = scenario.duration_s;
  config.control_rate_hz = scenario.firmware.control_rate_hz;
  config.period_ns = std::llround(control_period_s(scenario) * 1e9);
  config.fault_seed = scenario.fleet.fault_seed;
  config.lockstep_timeout_ms = scenario.fleet.lockstep_timeout_ms;
  config.neighbourhood = scenario_neighbourhood(scenario);
  config.nav_timeout_ms = scenario.fleet.nav_timeout_ms;
  config.fault_record_path = fault_record_path;
  return make_vessel_harness(config);
}

bool vessel_has_harness() { return true; }

}  // namespace flotilla
