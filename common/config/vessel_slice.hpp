// One vessel computer's slice of the scenario (firmware/app/vessel_config.hpp), built here, above
// the firmware: the vessel process never sees the Scenario itself.
#pragma once

#include "common/config/process_options.hpp"
#include "firmware/app/vessel_config.hpp"

namespace flotilla {

// vessel_id: 1..scenario.vessels.size() (checked by the caller).
VesselConfig vessel_config(const Scenario& scenario, std::int32_t vessel_id, ClockMode clock);

}  // namespace flotilla
