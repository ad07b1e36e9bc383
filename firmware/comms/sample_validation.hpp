// Validation of what arrives from the network before it may reach the control law: NaN or Inf,
// an unknown or another vessel's id, a stamp that is stale, from the future or inconsistent with
// the sequence number, physically impossible values, samples out of order. Every rejection has a
// reason, and the comms layer counts them for Telemetry. Pure: no DDS.
#pragma once

#include <array>
#include <cstdint>

namespace flotilla {

enum class RejectReason : std::uint8_t { kAccepted, kNonFinite, kBadId, kBadStamp, kImpossible, kOutOfOrder };

struct ValidationLimits {
  double max_abs_position_m = 1e5;
  double max_speed_mps = 30.0;       // a 1.3 m model ship; anything faster is a bad sample
  double max_yaw_rate_radps = 20.0;
  double max_abs_heading_rad = 1e4;  // headings are unwrapped, but not without bound
  double control_period_s = 0.01;    // stamp = seq * control period, for every state sample
  double max_stamp_lead_s = 1.0;     // a neighbour's stamp may run ahead of ours by this much
  double max_stamp_lag_s = 1.0;      // and behind by this much
};

// The fields shared by SensorState and NavState.
struct StateFields {
  std::int32_t vessel_id = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::array<double, 3> eta{};
  std::array<double, 3> nu{};
};

// Own SensorState. last_seq: the last accepted one's sequence (0 before any).
RejectReason validate_sensor_state(const StateFields& sample, std::int32_t own_id, bool mission_running,
                                   std::uint64_t last_seq, const ValidationLimits& limits);

// A neighbour's NavState. vessel_count: the mission's (ids 1..vessel_count), or 0 before the
// mission is known (ids 1..16). own_time_s: the stamp of our own latest state, or < 0 if none.
// last_seq: the last accepted sequence of that neighbour (0 before any).
RejectReason validate_nav_state(const StateFields& sample, std::int32_t own_id, int vessel_count, double own_time_s,
                                std::uint64_t last_seq, const ValidationLimits& limits);

// Shared checks: finite, physically possible, stamp consistent with seq.
RejectReason validate_state_values(const StateFields& sample, const ValidationLimits& limits);

}  // namespace flotilla
