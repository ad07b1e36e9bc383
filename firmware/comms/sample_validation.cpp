#include "firmware/comms/sample_validation.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/control/formation_schedule.hpp"

namespace flotilla {

namespace {

// The pre-mission state: sent again and again while the mission waits, stamp 0.
bool pre_mission(const StateFields& s) { return !s.running && s.seq == 0; }

// The latest mission time a running sample may carry: the mission's duration (or, before it
// is known, the longest a scenario may have) plus the margin.
double mission_bound_s(const ReceiverClock& clock, const ValidationLimits& limits) {
  const double duration_s = clock.duration_s > 0.0 ? std::min(clock.duration_s, limits.max_mission_duration_s)
                                                   : limits.max_mission_duration_s;
  return duration_s + limits.mission_margin_s;
}

// Against the last accepted sample of the stream: older, or the same again.
RejectReason order(const StateFields& s, const StreamHistory& last) {
  if (!last.seen) return RejectReason::kAccepted;
  if (s.seq < last.seq) return RejectReason::kOutOfOrder;
  if (s.seq == last.seq && s.running == last.running && !pre_mission(s)) return RejectReason::kRepeated;
  return RejectReason::kAccepted;
}

}  // namespace

RejectReason validate_state_values(const StateFields& s, const ValidationLimits& limits) {
  bool finite = std::isfinite(s.stamp_s);
  for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(s.eta[static_cast<std::size_t>(k)]) && std::isfinite(s.nu[static_cast<std::size_t>(k)]);
  if (!finite) return RejectReason::kNonFinite;
  if (std::abs(s.eta[0]) > limits.max_abs_position_m || std::abs(s.eta[1]) > limits.max_abs_position_m ||
      std::abs(s.eta[2]) > limits.max_abs_heading_rad || std::hypot(s.nu[0], s.nu[1]) > limits.max_speed_mps ||
      std::abs(s.nu[2]) > limits.max_yaw_rate_radps) {
    return RejectReason::kImpossible;
  }
  // In double: no integer product of seq can overflow here.
  const double expected_stamp_s = static_cast<double>(s.seq) * limits.control_period_s;
  if (s.stamp_s < 0.0 || std::abs(s.stamp_s - expected_stamp_s) > 1e-6 * (1.0 + expected_stamp_s)) {
    return RejectReason::kBadStamp;
  }
  return RejectReason::kAccepted;
}

RejectReason validate_sensor_sample(const StateFields& s, std::int32_t own_id, const StreamHistory& last,
                                    const ReceiverClock& clock, const ValidationLimits& limits) {
  if (s.vessel_id != own_id) return RejectReason::kBadId;
  const RejectReason values = validate_state_values(s, limits);
  if (values != RejectReason::kAccepted) return values;
  if (!s.running && s.seq != 0) return RejectReason::kOutsideWindow;  // the plant waits with seq 0
  if (s.running && s.stamp_s > mission_bound_s(clock, limits)) return RejectReason::kOutsideWindow;
  if (s.running && clock.now_s >= 0.0 && s.stamp_s > clock.now_s + limits.max_stamp_lead_s)
    return RejectReason::kOutsideWindow;
  return order(s, last);
}

RejectReason validate_nav_sample(const StateFields& s, std::int32_t own_id, int vessel_count,
                                 const StreamHistory& last, const ReceiverClock& clock, const ValidationLimits& limits) {
  const int max_id = vessel_count > 0 ? vessel_count : kMaxVessels;
  if (s.vessel_id == own_id || s.vessel_id < 1 || s.vessel_id > max_id) return RejectReason::kBadId;
  const RejectReason values = validate_state_values(s, limits);
  if (values != RejectReason::kAccepted) return values;
  const bool has_clock = clock.now_s >= 0.0;
  if (has_clock && (s.stamp_s > clock.now_s + limits.max_stamp_lead_s || s.stamp_s < clock.now_s - limits.max_stamp_lag_s))
    return RejectReason::kOutsideWindow;
  if (!has_clock && s.stamp_s > mission_bound_s(clock, limits)) return RejectReason::kOutsideWindow;
  // A reference from beyond the window (taken before we had a clock) locks nothing out.
  const bool reference = last.seen && !(has_clock && last.stamp_s > clock.now_s + limits.max_stamp_lead_s);
  return reference ? order(s, last) : RejectReason::kAccepted;
}

RejectReason validate_sensor_state(const StateFields& sample, std::int32_t own_id, bool mission_running,
                                   std::uint64_t last_seq, const ValidationLimits& limits) {
  const StreamHistory last{mission_running, mission_running, last_seq,
                           static_cast<double>(last_seq) * limits.control_period_s};
  return validate_sensor_sample(sample, own_id, last, ReceiverClock{}, limits);
}

RejectReason validate_nav_state(const StateFields& sample, std::int32_t own_id, int vessel_count, double own_time_s,
                                std::uint64_t last_seq, const ValidationLimits& limits) {
  const StreamHistory last{last_seq > 0, true, last_seq, static_cast<double>(last_seq) * limits.control_period_s};
  return validate_nav_sample(sample, own_id, vessel_count, last, ReceiverClock{own_time_s, 0.0}, limits);
}

}  // namespace flotilla
