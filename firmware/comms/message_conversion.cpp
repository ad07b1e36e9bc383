#include "firmware/comms/message_conversion.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla {

void RejectCounters::count(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kAccepted: accepted.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kNonFinite: non_finite.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kBadId: bad_id.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kBadStamp: bad_stamp.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kImpossible: impossible.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kOutOfOrder: out_of_order.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kRepeated: repeated.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kOutsideWindow: outside_window.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kMissionRefused: mission_refused.fetch_add(1, std::memory_order_relaxed); break;
  }
}

// A FormationCommand as the mission the control law uses; false if it is malformed.
bool to_mission(const msg::FormationCommand& c, std::int32_t own_id, MissionSnapshot& out) {
  if (c.vessel_count() < 1 || c.vessel_count() > kMaxVessels || own_id > c.vessel_count()) return false;
  if (c.phase_count() < 1 || c.phase_count() > kMaxFormationPhases || c.reference_kind() > 2) return false;
  if (c.mission_state() > msg::kMissionStopped) return false;
  MissionSnapshot m;
  m.valid = true;
  m.epoch = c.epoch();
  m.state = c.mission_state();
  m.vessel_count = c.vessel_count();
  m.duration_s = c.duration_s();
  m.reference.kind = static_cast<ReferenceKind>(c.reference_kind());
  m.reference.origin_m = Vector2(c.reference_origin_m()[0], c.reference_origin_m()[1]);
  m.reference.speed_mps = c.reference_speed_mps();
  m.reference.amplitude_m = c.reference_amplitude_m();
  m.reference.angular_frequency_radps = c.reference_angular_frequency_radps();
  m.reference.course_rad = c.reference_course_rad();
  m.reference.radius_m = c.reference_radius_m();
  m.formation.vessel_count = m.vessel_count;
  m.formation.phase_count = c.phase_count();
  bool finite = std::isfinite(m.duration_s) && m.reference.origin_m.allFinite() && std::isfinite(m.reference.speed_mps) &&
                std::isfinite(m.reference.amplitude_m) && std::isfinite(m.reference.angular_frequency_radps) &&
                std::isfinite(m.reference.course_rad) && std::isfinite(m.reference.radius_m);
  for (int k = 0; k < m.formation.phase_count; ++k) {
    const msg::FormationPhase& phase = c.phases()[static_cast<std::size_t>(k)];
    FormationPhase& target = m.formation.phases[static_cast<std::size_t>(k)];
    target.effective_from_s = phase.effective_from_s();
    finite = finite && std::isfinite(target.effective_from_s);
    for (int i = 0; i < m.vessel_count; ++i) {
      const auto& l = phase.offsets_m()[static_cast<std::size_t>(i)];
      target.offsets_m[static_cast<std::size_t>(i)] = Vector2(l[0], l[1]);
      finite = finite && std::isfinite(l[0]) && std::isfinite(l[1]);
    }
  }
  if (!finite) return false;
  out = m;
  return true;
}

void RecentTransitions::add(const ModeTransitionEvent& event) {
  ++total;
  if (count == static_cast<int>(events.size())) {
    std::copy(events.begin() + 1, events.end(), events.begin());
    --count;
  }
  events[static_cast<std::size_t>(count++)] = event;
}

void fill_waiting_command(msg::ActuatorCommand& command) {
  command.sensor_seq(0);
  command.sensor_plant_send_ns(0);
  command.stamp_s(0.0);
  command.tau({0.0, 0.0, 0.0});
  command.mode(msg::kModeWaiting);
}

void fill_telemetry(msg::Telemetry& telemetry, const StepReport& report, const LoopStats& stats,
                    const RejectCounters& rejects, const RecentTransitions& recent) {
  telemetry.stamp_s(report.stamp_s);
  telemetry.mode(static_cast<std::uint8_t>(report.mode));
  telemetry.mode_reasons(report.mode_reasons);
  telemetry.transition_count(static_cast<std::uint32_t>(recent.total));
  telemetry.recent_transition_count(static_cast<std::uint16_t>(recent.count));
  for (int k = 0; k < recent.count; ++k) {
    msg::ModeTransition& t = telemetry.recent_transitions()[static_cast<std::size_t>(k)];
    t.stamp_s(recent.events[static_cast<std::size_t>(k)].stamp_s);
    t.from_mode(static_cast<std::uint8_t>(recent.events[static_cast<std::size_t>(k)].from));
    t.to_mode(static_cast<std::uint8_t>(recent.events[static_cast<std::size_t>(k)].to));
    t.reason(recent.events[static_cast<std::size_t>(k)].reasons);
  }
  telemetry.rt_granted(stats.granted);
  telemetry.rt_fifo_priority(stats.fifo_priority);
  telemetry.rt_cpu(stats.cpu);
  telemetry.cycles(stats.cycles);
  telemetry.overruns(stats.overruns);
  telemetry.wakeup_latency_max_us(stats.wakeup_latency_max_us);
  telemetry.compute_mean_us(stats.cycles ? stats.compute_total_us / static_cast<double>(stats.cycles) : 0.0);
  telemetry.compute_max_us(stats.compute_max_us);
  telemetry.neighbour_count(static_cast<std::uint16_t>(report.neighbour_count));
  telemetry.obstacle_count(static_cast<std::uint16_t>(report.obstacle_count));
  const int listed = report.neighbour_count + report.obstacle_count;
  for (int k = 0; k < kMaxNeighbours; ++k) {
    telemetry.neighbour_ids()[static_cast<std::size_t>(k)] = k < listed ? report.neighbour_ids[static_cast<std::size_t>(k)] : 0;
    telemetry.neighbour_age_s()[static_cast<std::size_t>(k)] = k < listed ? report.neighbour_age_s[static_cast<std::size_t>(k)] : 0.0;
  }
  telemetry.rejected_non_finite(rejects.non_finite.load());
  telemetry.rejected_bad_id(rejects.bad_id.load());
  telemetry.rejected_bad_stamp(rejects.bad_stamp.load());
  telemetry.rejected_impossible(rejects.impossible.load());
  telemetry.rejected_out_of_order(rejects.out_of_order.load());
  telemetry.rejected_repeated(rejects.repeated.load());
  telemetry.rejected_outside_window(rejects.outside_window.load());
  telemetry.rejected_mission_refused(rejects.mission_refused.load());
  telemetry.accepted_samples(rejects.accepted.load());
  telemetry.tau({report.tau_n(0), report.tau_n(1), report.tau_n(2)});
  const ControllerDiagnostics& diag = report.diagnostics;
  telemetry.psi({diag.psi(0), diag.psi(1), diag.psi(2)});
  telemetry.sigma({diag.sigma(0), diag.sigma(1), diag.sigma(2)});
  telemetry.potential_sum(diag.potential_sum);
  telemetry.robust_gain(diag.robust_gain);
  telemetry.controller_faults(diag.faults);
  for (int k = 0; k < kParameterCount; ++k) telemetry.theta_hat()[static_cast<std::size_t>(k)] = report.theta_hat(k);
  telemetry.saturated_steps(report.saturated_steps);
  telemetry.reentries(static_cast<std::uint32_t>(report.reentries));
  telemetry.reentry_left_s(diag.reentry_left_s);
  telemetry.adaptation_frozen(diag.adaptation_frozen);
}

}  // namespace flotilla
