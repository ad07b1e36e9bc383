// Validation of what arrives from the network before it may reach the control law: NaN or Inf,
// an unknown or another vessel's id, a stamp inconsistent with the sequence number, physically
// impossible values, samples out of order or repeated, a sequence outside the window of the
// receiver's own clock (or, before it has one, beyond the mission), and FormationCommands that
// would go back in epoch, reuse one with other content or contradict the mission in force. The
// checks assume a forger who sends plausible, self-consistent samples: a sample from the future
// never becomes the reference for the next ones. Every rejection has a reason, and the comms
// layer counts them for Telemetry. Pure: no DDS, no heap.
#pragma once

#include <array>
#include <cstdint>

#include "common/reject_reason.hpp"  // RejectReason; FormationCommand acceptance (shared with the plant)

namespace flotilla {

struct ValidationLimits {
  double max_abs_position_m = 1e5;
  double max_speed_mps = 30.0;       // a 1.3 m model ship; anything faster is a bad sample
  double max_yaw_rate_radps = 20.0;
  double max_abs_heading_rad = 1e4;  // headings are unwrapped, but not without bound
  double control_period_s = 0.01;    // stamp = seq * control period, for every state sample
  double max_stamp_lead_s = 1.0;     // a sample's stamp may run ahead of the receiver's clock by this much
  double max_stamp_lag_s = 1.0;      // and a neighbour's behind it by this much
  double mission_margin_s = 10.0;    // no running sample beyond the mission's duration plus this
  double max_mission_duration_s = 86400.0;  // the mission's bound before it is known (the scenario loader's)
};

// The fields shared by SensorState and NavState.
struct StateFields {
  std::int32_t vessel_id = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::array<double, 3> eta{};
  std::array<double, 3> nu{};
  // SensorState.mission_running; NavState: mode is not waiting. A sample that is not running
  // and has seq 0 is the pre-mission state: sent again and again, never a repeat.
  bool running = true;
};

// The last accepted sample of one stream (own SensorState, or one neighbour's NavState).
struct StreamHistory {
  bool seen = false;
  bool running = false;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  void accept(const StateFields& s) noexcept { *this = StreamHistory{true, s.running, s.seq, s.stamp_s}; }
};

// The receiver's clock as the comms layer reads it when a sample arrives.
struct ReceiverClock {
  double now_s = -1.0;      // mission time now by the receiver's own clock; < 0: none yet
  double duration_s = 0.0;  // the mission's planned duration; <= 0: not known yet
};

// Own SensorState. The clock is the vessel's own: in real time the mission time of its first
// running sample plus the wall time since (the plant never runs ahead of the wall clock), in
// lockstep the last accepted running sample's (the plant's tick drives it). A running sample
// more than max_stamp_lead_s ahead of it, or beyond the mission, is outside the window; a sample
// that is not running must be the pre-mission one (seq 0).
RejectReason validate_sensor_sample(const StateFields& sample, std::int32_t own_id, const StreamHistory& last,
                                    const ReceiverClock& clock, const ValidationLimits& limits);

// A neighbour's NavState. vessel_count: the mission's (ids 1..vessel_count), or 0 before the
// mission is known (ids 1..16). clock.now_s: our own mission time (our latest own stamp, in real
// time plus the wall time since). The stamp must lie within [now - lag, now + lead]; without a
// clock, within the mission. A last sample that is itself ahead of the window (accepted before
// we had a clock) is no reference: it cannot lock the neighbour's genuine samples out.
RejectReason validate_nav_sample(const StateFields& sample, std::int32_t own_id, int vessel_count,
                                 const StreamHistory& last, const ReceiverClock& clock, const ValidationLimits& limits);

// Shared checks: finite, physically possible, stamp consistent with seq.
RejectReason validate_state_values(const StateFields& sample, const ValidationLimits& limits);

// The former stateless forms (tools/tests that know no history): last_seq 0 means none
// accepted; own_time_s < 0 means no clock. Same rules as above.
RejectReason validate_sensor_state(const StateFields& sample, std::int32_t own_id, bool mission_running,
                                   std::uint64_t last_seq, const ValidationLimits& limits);
RejectReason validate_nav_state(const StateFields& sample, std::int32_t own_id, int vessel_count, double own_time_s,
                                std::uint64_t last_seq, const ValidationLimits& limits);

}  // namespace flotilla
