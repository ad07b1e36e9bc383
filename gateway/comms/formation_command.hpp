// The mission as a FormationCommand: the gateway's vessel count, duration, reference p_od(t) and
// formation schedule, with an epoch and a mission state. Unused phase and vessel slots are zero.
#pragma once

#include <cstdint>

#include "gateway/app/gateway_config.hpp"
#include "flotilla.h"

namespace flotilla::gateway {

// reference_kind on the wire: 0 sinusoid, 1 straight line, 2 circle.
std::uint8_t reference_kind_code(ReferenceKind kind);

msg::FormationCommand make_formation_command(const GatewayConfig& config, std::uint32_t epoch, std::uint8_t mission_state);

}  // namespace flotilla::gateway
