// The gateway's slice of a validated scenario (gateway/app/gateway_config.hpp): what the shore
// side needs and nothing else. Pure copying and filtering; the loader validated every value.
#pragma once

#include "common/config/process_options.hpp"  // ClockMode
#include "common/config/scenario.hpp"

#include <vector>
#include "gateway/app/gateway_config.hpp"

namespace flotilla {

// `scenario` as loaded (with --set overrides and any --domain / --transport already applied);
// `clock` the run's clock.
gateway::GatewayConfig gateway_config(const Scenario& scenario, ClockMode clock);

// How many vessels each vessel (index 0: vessel 1) must hear before the mission starts: every
// other one, or with a limited neighbourhood those whose start is within its filter radius
// (what the middleware delivers to a vessel at rest at its start).
std::vector<int> expected_neighbours_at_start(const Scenario& scenario);

// The faults of `timeline` that concern the gateway's endpoint: network faults with a link out of
// the gateway (their other links removed) and stop_gateway entries, in the timeline's order.
FaultTimeline gateway_fault_timeline(const FaultTimeline& timeline);

}  // namespace flotilla
