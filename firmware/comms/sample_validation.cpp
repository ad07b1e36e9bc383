#include "firmware/comms/sample_validation.hpp"

#include <cmath>

#include "firmware/control/formation_schedule.hpp"

namespace flotilla {

RejectReason validate_state_values(const StateFields& s, const ValidationLimits& limits) {
  bool finite = std::isfinite(s.stamp_s);
  for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(s.eta[static_cast<std::size_t>(k)]) && std::isfinite(s.nu[static_cast<std::size_t>(k)]);
  if (!finite) return RejectReason::kNonFinite;
  if (std::abs(s.eta[0]) > limits.max_abs_position_m || std::abs(s.eta[1]) > limits.max_abs_position_m ||
      std::abs(s.eta[2]) > limits.max_abs_heading_rad || std::hypot(s.nu[0], s.nu[1]) > limits.max_speed_mps ||
      std::abs(s.nu[2]) > limits.max_yaw_rate_radps) {
    return RejectReason::kImpossible;
  }
  const double expected_stamp_s = static_cast<double>(s.seq) * limits.control_period_s;
  if (s.stamp_s < 0.0 || std::abs(s.stamp_s - expected_stamp_s) > 1e-6 * (1.0 + expected_stamp_s)) {
    return RejectReason::kBadStamp;
  }
  return RejectReason::kAccepted;
}

RejectReason validate_sensor_state(const StateFields& s, std::int32_t own_id, bool mission_running,
                                   std::uint64_t last_seq, const ValidationLimits& limits) {
  if (s.vessel_id != own_id) return RejectReason::kBadId;
  const RejectReason values = validate_state_values(s, limits);
  if (values != RejectReason::kAccepted) return values;
  if (mission_running && s.seq < last_seq) return RejectReason::kOutOfOrder;
  return RejectReason::kAccepted;
}

RejectReason validate_nav_state(const StateFields& s, std::int32_t own_id, int vessel_count, double own_time_s,
                                std::uint64_t last_seq, const ValidationLimits& limits) {
  const int max_id = vessel_count > 0 ? vessel_count : kMaxVessels;
  if (s.vessel_id == own_id || s.vessel_id < 1 || s.vessel_id > max_id) return RejectReason::kBadId;
  const RejectReason values = validate_state_values(s, limits);
  if (values != RejectReason::kAccepted) return values;
  if (own_time_s >= 0.0 && (s.stamp_s > own_time_s + limits.max_stamp_lead_s ||
                            s.stamp_s < own_time_s - limits.max_stamp_lag_s)) {
    return RejectReason::kBadStamp;
  }
  if (s.seq < last_seq) return RejectReason::kOutOfOrder;
  return RejectReason::kAccepted;
}

}  // namespace flotilla
