// The vessel process's link to the simulation harness (harness/): harness_link.cpp builds it when
// the harness is in the build (FLOTILLA_HARNESS=ON), harness_absent.cpp otherwise. The only place
// of firmware/ that may include harness/ (tools/lint/check_layering.py).
#pragma once

#include <memory>
#include <string>

#include "common/config/process_options.hpp"
#include "firmware/comms/vessel_harness.hpp"

namespace flotilla {

// Null with an empty `error`: the vessel runs without a harness (a flight build, or nothing in
// the scenario needs one). Null with `error`: the scenario needs a harness this build lacks.
// fault_record_path: where the harness records when the faults it applies started and ended
// (--fault-record; empty: nowhere).
std::unique_ptr<VesselHarness> link_vessel_harness(const Scenario& scenario, std::int32_t vessel_id, ClockMode clock,
                                                   const std::string& fault_record_path, std::string& error);

// True when this flotilla-vessel was built with the simulation harness.
bool vessel_has_harness();

}  // namespace flotilla
