// A flotilla-vessel built with FLOTILLA_HARNESS=OFF: no simulation harness at all. It flies in
// real time on what the network gives it; a scenario that needs the harness is refused.
#include "firmware/app/harness_link.hpp"

namespace flotilla {

std::unique_ptr<VesselHarness> link_vessel_harness(const Scenario& scenario, std::int32_t /*vessel_id*/,
                                                   ClockMode clock, const std::string& /*fault_record_path*/,
                                                   std::string& error) {
  const bool injected_faults = has_network_faults(scenario.faults) && scenario.fleet.network != "namespaces";
  if (clock == ClockMode::kLockstep || injected_faults) {
    error = std::string("this flotilla-vessel was built without the simulation harness (FLOTILLA_HARNESS=OFF): it cannot ") +
            (clock == ClockMode::kLockstep ? "run the lockstep clock" : "inject the scenario's network faults") +
            "; use a build with the harness";
  }
  return nullptr;
}

bool vessel_has_harness() { return false; }

}  // namespace flotilla
