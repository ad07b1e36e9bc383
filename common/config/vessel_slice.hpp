// One vessel computer's slice of the scenario (firmware/app/vessel_config.hpp), built here, above
// the firmware: the vessel process never sees the Scenario itself.
#pragma once

#include "common/config/process_options.hpp"
#include "firmware/app/vessel_config.hpp"

namespace flotilla {

// Whom a vessel hears: limited to its neighbourhood with the local potential and
// fleet.neighbourhood "sensing", otherwise every vessel of the mission.
Neighbourhood scenario_neighbourhood(const Scenario& scenario);

// vessel_id: 1..scenario.vessels.size() (checked by the caller).
VesselConfig vessel_config(const Scenario& scenario, std::int32_t vessel_id, ClockMode clock);

}  // namespace flotilla
