// The formation offsets l_i over a mission: the initial formation and up to three scheduled
// changes ("a new formation at t = 60 s"), each effective from a mission time. Pure, no heap.
#pragma once

#include <array>
#include <cstdint>

#include "common/fleet_capacity.hpp"
#include "firmware/control/neighbour_table.hpp"

namespace flotilla {

// kMaxVessels and kMaxFormationPhases: common/fleet_capacity.hpp.

struct FormationPhase {
  double effective_from_s = 0.0;
  std::array<Vector2, kMaxVessels> offsets_m{};  // vessel id i at index i - 1
};

struct FormationSchedule {
  std::array<FormationPhase, kMaxFormationPhases> phases{};
  int phase_count = 0;  // phases in increasing effective_from_s; the first starts at 0
  int vessel_count = 0;

  // The offset of vessel `vessel_id` (1..vessel_count) at mission time t_s.
  const Vector2& offset(std::int32_t vessel_id, double t_s) const noexcept {
    int active = 0;
    for (int k = 1; k < phase_count; ++k) {
      if (t_s >= phases[static_cast<std::size_t>(k)].effective_from_s) active = k;
    }
    return phases[static_cast<std::size_t>(active)].offsets_m[static_cast<std::size_t>(vessel_id - 1)];
  }
};

}  // namespace flotilla
