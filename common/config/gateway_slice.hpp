// The gateway's slice of a validated scenario (gateway/app/gateway_config.hpp): what the shore
// side needs and nothing else. Pure copying and filtering; the loader validated every value.
#pragma once

#include "common/config/process_options.hpp"  // ClockMode
#include "common/config/scenario.hpp"
#include "gateway/app/gateway_config.hpp"

namespace flotilla {

// `scenario` as loaded (with --set overrides and any --domain / --transport already applied);
// `clock` the run's clock.
gateway::GatewayConfig gateway_config(const Scenario& scenario, ClockMode clock);

// The faults of `timeline` that concern the gateway's endpoint: network faults with a link out of
// the gateway (their other links removed) and stop_gateway entries, in the timeline's order.
FaultTimeline gateway_fault_timeline(const FaultTimeline& timeline);

}  // namespace flotilla
