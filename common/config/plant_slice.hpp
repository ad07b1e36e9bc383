// The plant's slice of a scenario (plant/simulation/plant_config.hpp): what flotilla-plant needs
// and nothing else. The scenario is validated at load; this only selects and copies.
#pragma once

#include "common/config/process_options.hpp"
#include "common/config/scenario.hpp"
#include "plant/simulation/plant_config.hpp"

namespace flotilla {

// `clock` selects the threads' real-time requests (lockstep leaves Fast DDS's threads at normal
// scheduling) and the plant's clock.
PlantConfig plant_config(const Scenario& scenario, ClockMode clock);

}  // namespace flotilla
