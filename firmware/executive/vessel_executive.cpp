#include "firmware/executive/vessel_executive.hpp"

#include <algorithm>

namespace flotilla {

const char* vessel_mode_name(VesselMode mode) noexcept {
  switch (mode) {
    case VesselMode::kWaiting: return "waiting";
    case VesselMode::kNominal: return "nominal";
    case VesselMode::kDegraded: return "degraded";
    case VesselMode::kFailsafe: return "failsafe";
  }
  return "?";
}

VesselExecutive::VesselExecutive(const ExecutiveConfig& config) noexcept
    : config_(config), controller_(config.controller, config.theta_hat_initial) {}

void VesselExecutive::enter(VesselMode mode, std::uint32_t reasons, double stamp_s) noexcept {
  if (mode != mode_) transitions_.push(ModeTransitionEvent{stamp_s, mode_, mode, reasons});
  mode_ = mode;
  reasons_ = reasons;
}

// The neighbours of the mission (also while waiting, so that Telemetry shows who is seen before
// the mission starts): first those heard within nav_timeout, then the silent ones kept as
// obstacles, predicted and then held (ExecutiveConfig), in the report's ids after the fresh ones.
void VesselExecutive::fill_neighbour_table(const NeighbourSnapshot& neighbours, const MissionSnapshot& mission,
                                           double t_s, std::int64_t now_ns, StepReport& report) noexcept {
  const int max_id = mission.valid ? mission.vessel_count : kMaxVessels;
  table_.clear();
  for (const bool obstacles : {false, true}) {
    for (int k = 0; k < neighbours.count; ++k) {
      const NeighbourSample& n = neighbours.entries[static_cast<std::size_t>(k)];
      if (n.vessel_id == config_.vessel_id || n.vessel_id < 1 || n.vessel_id > max_id) continue;
      const std::int64_t age_ns = now_ns - n.received_ns;
      const bool silent = age_ns > config_.nav_timeout_ns;  // lockstep: in mission time
      if (silent != obstacles || (silent && age_ns > config_.neighbour_forget_ns)) continue;
      const Vector2 offset = mission.valid ? mission.formation.offset(n.vessel_id, t_s) : Vector2::Zero();
      NeighbourEntry entry{n.vessel_id, n.eta, n.nu, offset, n.stamp_s, silent};
      if (silent) {
        const std::int64_t predicted_ns = std::min(age_ns, config_.nav_timeout_ns + config_.neighbour_predict_ns);
        const double dt_s = static_cast<double>(predicted_ns) * 1e-9;
        const Vector3 eta_dot = rotation_body_to_earth(n.eta(2)) * n.nu;
        entry.eta.head<2>() += eta_dot.head<2>() * dt_s;
        entry.eta(2) = wrap_angle_rad(n.eta(2) + eta_dot(2) * dt_s);
        if (age_ns > predicted_ns) entry.nu.setZero();  // held: no longer moving
      }
      if (!table_.upsert(entry)) continue;
      const std::size_t slot = static_cast<std::size_t>(report.neighbour_count + report.obstacle_count);
      (silent ? report.obstacle_count : report.neighbour_count)++;
      report.neighbour_ids[slot] = n.vessel_id;
      report.neighbour_age_s[slot] = static_cast<double>(age_ns) * 1e-9;
    }
  }
}

StepReport VesselExecutive::step(const SensorSample& sensor, const NeighbourSnapshot& neighbours,
                                 const MissionSnapshot& mission, std::int64_t now_ns) noexcept {
  StepReport report;
  report.step = ++steps_;
  // The tick answered, and its mission time: the sample's, or in a lockstep tick that runs on an
  // older sample the tick's (later by the ticks in between). The control law works at the
  // sample's own time t_s.
  const std::uint64_t tick = std::max(sensor.tick, sensor.seq);
  const double t_s = sensor.stamp_s;
  const double step_t_s = t_s + static_cast<double>(tick - sensor.seq) * config_.control_period_s;
  report.sensor_seq = tick;
  report.sensor_plant_send_ns = sensor.plant_send_ns;
  report.stamp_s = step_t_s;
  report.eta = sensor.eta;
  report.nu = sensor.nu;

  fill_neighbour_table(neighbours, mission, t_s, now_ns, report);

  const bool running = sensor.valid && sensor.mission_running && mission.valid && mission.state == 1;
  if (!running) {
    enter(VesselMode::kWaiting, reason_bit(ModeReason::kNoMission), step_t_s);
    report.mode = mode_;
    report.mode_reasons = reasons_;
    report.theta_hat = controller_.theta_hat();
    return report;
  }

  std::uint32_t reasons = 0;
  const bool sensor_stale = now_ns - sensor.received_ns > config_.sensor_timeout_ns;  // lockstep: in mission time
  if (sensor_stale) reasons |= reason_bit(ModeReason::kSensorStale);
  if (report.neighbour_count < mission.vessel_count - 1) reasons |= reason_bit(ModeReason::kNeighbourLost);

  Vector3 tau = Vector3::Zero();
  if (!sensor_stale) {
    if (stepped_ && sensor.seq == last_stepped_seq_) {
      tau = last_tau_n_;  // no new measurement since the last step: hold, do not integrate again
      report.diagnostics = last_diagnostics_;
    } else {
      // A sequence that went backwards (a restarted plant) starts a new stream: one period.
      const double ticks = stepped_ && sensor.seq > last_stepped_seq_ ? static_cast<double>(sensor.seq - last_stepped_seq_) : 1.0;
      const double dt_s = std::clamp(ticks, 1.0, 5.0) * config_.control_period_s;
      ControllerInput input;
      input.t_s = t_s;
      input.vessel_id = config_.vessel_id;
      input.eta = sensor.eta;
      input.nu = sensor.nu;
      input.offset_m = mission.formation.offset(config_.vessel_id, t_s);
      input.reference = reference_for_offset(evaluate_reference(mission.reference, t_s), input.offset_m);
      input.neighbours = &table_;
      const ControllerOutput out = controller_.step(input, dt_s);
      tau = out.tau_n;
      report.diagnostics = out.diagnostics;
      last_diagnostics_ = out.diagnostics;
      stepped_ = true;
      last_stepped_seq_ = sensor.seq;
    }
    if (report.diagnostics.faults & kFatalControllerFaults) reasons |= reason_bit(ModeReason::kControllerFault);
  }
  last_tau_n_ = tau;

  const VesselMode mode = (reasons & (reason_bit(ModeReason::kSensorStale) | reason_bit(ModeReason::kControllerFault)))
                              ? VesselMode::kFailsafe
                              : (reasons ? VesselMode::kDegraded : VesselMode::kNominal);
  if (mode != VesselMode::kFailsafe) {
    last_nominal_tau_n_ = tau;
  } else {
    const bool hold = config_.hold_last_command && sensor_stale && !(reasons & reason_bit(ModeReason::kControllerFault)) &&
                      now_ns - sensor.received_ns - config_.sensor_timeout_ns <= config_.hold_last_command_ns;
    tau = hold ? last_nominal_tau_n_ : Vector3::Zero();
  }
  enter(mode, reasons, step_t_s);
  report.publish_command = true;
  report.tau_n = tau;
  report.mode = mode_;
  report.mode_reasons = reasons_;
  report.theta_hat = controller_.theta_hat();
  return report;
}

}  // namespace flotilla
