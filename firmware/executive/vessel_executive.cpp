#include "firmware/executive/vessel_executive.hpp"

#include <algorithm>
#include <limits>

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
    : config_(config),
      controller_(config.controller, config.checkpoint_valid ? config.checkpoint_theta_hat : config.theta_hat_initial) {
  neighbour_healthy_since_ns_.fill(kNeverLost);
  forgotten_stamp_s_.fill(std::numeric_limits<double>::quiet_NaN());
  if (config.checkpoint_valid) checkpoint_use_ = CheckpointUse::kPending;
}

// A checkpoint is the estimate of its own mission time: one older than checkpoint_max_age_s (a
// vessel down for long, the water and the formation moved on) is not trusted as fresh.
void VesselExecutive::decide_checkpoint(double t_s) noexcept {
  if (checkpoint_use_ != CheckpointUse::kPending) return;
  checkpoint_age_s_ = t_s - config_.checkpoint_stamp_s;
  const bool fresh = checkpoint_age_s_ >= 0.0 && checkpoint_age_s_ <= config_.checkpoint_max_age_s;
  checkpoint_use_ = fresh ? CheckpointUse::kUsed : CheckpointUse::kTooOld;
  if (!fresh) controller_.set_theta_hat(config_.theta_hat_initial);
}

bool VesselExecutive::sensor_recovered(bool stale, std::int64_t now_ns) noexcept {
  if (stale) {
    sensor_healthy_since_ns_ = kLost;
    return false;
  }
  if (sensor_healthy_since_ns_ == kNeverLost) return true;
  if (sensor_healthy_since_ns_ == kLost) sensor_healthy_since_ns_ = now_ns;
  if (now_ns - sensor_healthy_since_ns_ < config_.sensor_recovery_ns) return false;
  sensor_healthy_since_ns_ = kNeverLost;
  return true;
}

void VesselExecutive::enter(VesselMode mode, std::uint32_t reasons, double clock_s) noexcept {
  if (mode != mode_) transitions_.push(ModeTransitionEvent{clock_s, mode_, mode, reasons});
  mode_ = mode;
  reasons_ = reasons;
}

// The neighbours of the mission (also while waiting, so that Telemetry shows who is seen before
// the mission starts): first those heard within nav_timeout, then the silent ones kept as
// obstacles, predicted and then held (ExecutiveConfig), in the report's ids after the fresh ones.
// A limited neighbourhood (the local potential) takes only those within its table radius of
// `own` (before the mission its filter radius); a silent one beyond it is forgotten until it is
// heard again: it may have left the neighbourhood, whose NavStates the middleware no longer delivers.
void VesselExecutive::fill_neighbour_table(const NeighbourSnapshot& neighbours, const MissionSnapshot& mission,
                                           const Pose* own, double t_s, std::int64_t now_ns, bool running,
                                           StepReport& report) noexcept {
  const int max_id = mission.valid ? mission.vessel_count : kMaxVessels;
  const bool limited = config_.neighbourhood.limited() && own != nullptr;
  // Before the mission: whom the middleware delivers (the gateway's start-up check counts them).
  const double radius_m = running ? config_.neighbourhood.table_radius_m : config_.neighbourhood.filter_radius_m();
  table_.clear();
  for (const bool obstacles : {false, true}) {
    for (int k = 0; k < neighbours.count; ++k) {
      const NeighbourSample& n = neighbours.entries[static_cast<std::size_t>(k)];
      if (n.vessel_id == config_.vessel_id || n.vessel_id < 1 || n.vessel_id > max_id) continue;
      const auto id = static_cast<std::size_t>(n.vessel_id);
      const std::int64_t age_ns = now_ns - n.received_ns;
      const bool timed_out = age_ns > config_.nav_timeout_ns;  // lockstep: in mission time
      NeighbourEntry entry{n.vessel_id, n.eta, n.nu, Vector2::Zero(), n.stamp_s, false};
      if (timed_out) {
        const std::int64_t predicted_ns = std::min(age_ns, config_.nav_timeout_ns + config_.neighbour_predict_ns);
        const double dt_s = static_cast<double>(predicted_ns) * 1e-9;
        const Vector3 eta_dot = rotation_body_to_earth(n.eta(2)) * n.nu;
        entry.eta.head<2>() += eta_dot.head<2>() * dt_s;
        entry.eta(2) = wrap_angle_rad(n.eta(2) + eta_dot(2) * dt_s);
        if (age_ns > predicted_ns) entry.nu.setZero();  // held: no longer moving
      }
      std::int64_t& since = neighbour_healthy_since_ns_[id];
      if (limited && !Neighbourhood::within(entry.eta(0) - (*own)(0), entry.eta(1) - (*own)(1), radius_m)) {
        if (running && !obstacles) since = kNeverLost;  // out of range is not lost
        if (timed_out) forgotten_stamp_s_[id] = n.stamp_s;
        continue;
      }
      if (limited && timed_out && forgotten_stamp_s_[id] == n.stamp_s) continue;  // forgotten, not heard since
      // Hysteresis (running only; before the mission every neighbour counts as never lost): a
      // neighbour heard again stays an obstacle until it has been fresh for nav_recovery_ns.
      if (running && !obstacles) {
        if (timed_out) {
          since = kLost;
        } else {
          if (since == kLost) since = now_ns;
          if (since != kNeverLost && now_ns - since >= config_.nav_recovery_ns) since = kNeverLost;
        }
      }
      const bool recovering = !timed_out && since != kNeverLost;
      const bool silent = timed_out || recovering;
      if (silent != obstacles || (silent && age_ns > config_.neighbour_forget_ns)) continue;
      entry.offset_m = mission.valid ? mission.formation.offset(n.vessel_id, t_s) : Vector2::Zero();
      entry.obstacle_only = silent;
      if (!table_.upsert(entry)) continue;
      const std::size_t slot = static_cast<std::size_t>(report.neighbour_count + report.obstacle_count);
      (silent ? report.obstacle_count : report.neighbour_count)++;
      report.neighbour_ids[slot] = n.vessel_id;
      report.neighbour_age_s[slot] = static_cast<double>(age_ns) * 1e-9;
    }
  }
}

// Lost: a neighbour the law needs and does not hear. A limited neighbourhood needs those within
// its table radius (a silent one there is an obstacle); otherwise every vessel of the mission.
bool VesselExecutive::neighbour_lost(const StepReport& report, const MissionSnapshot& mission) const noexcept {
  return config_.neighbourhood.limited() ? report.obstacle_count > 0 : report.neighbour_count < mission.vessel_count - 1;
}

// The law's command on a fresh sample (the diagnostics into the report).
Vector3 VesselExecutive::fly(const SensorSample& sensor, const MissionSnapshot& mission, double t_s,
                             StepReport& report) noexcept {
  if (stepped_ && flying_ && sensor.seq == last_stepped_seq_) {
    report.diagnostics = last_diagnostics_;
    return last_tau_n_;  // no new measurement since the last step: hold, do not integrate again
  }
  // A gap (failsafe, a hold, the mission's start) is a new start for the law: a shaped
  // reference from where the vessel is, and one period. So is a sequence that went backwards
  // (a restarted plant). Otherwise the ticks since the last step, at most 5.
  if (!flying_) controller_.request_reentry();
  const double ticks = flying_ && stepped_ && sensor.seq > last_stepped_seq_
                           ? static_cast<double>(sensor.seq - last_stepped_seq_) : 1.0;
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
  if (out.diagnostics.saturated_axes != 0) ++saturated_steps_;
  report.diagnostics = out.diagnostics;
  last_diagnostics_ = out.diagnostics;
  stepped_ = true;
  last_stepped_seq_ = sensor.seq;
  return out.tau_n;
}

// What the thrusters get in `mode`: the law's tau, or in failsafe zero thrust or the held last
// command. stale_ns: how old the own sample is when it is stale (0 when fresh).
Vector3 VesselExecutive::command_in_mode(VesselMode mode, const Vector3& tau, std::uint32_t reasons,
                                         std::int64_t stale_ns) noexcept {
  if (mode != VesselMode::kFailsafe) {
    last_nominal_tau_n_ = tau;
    hold_expired_ = false;
    return tau;
  }
  // The hold lasts hold_last_command_ns of staleness, and through the recovery after it if it had
  // not expired by then.
  if (stale_ns > 0 && stale_ns - config_.sensor_timeout_ns > config_.hold_last_command_ns) hold_expired_ = true;
  const bool hold = config_.hold_last_command && !hold_expired_ && !(reasons & reason_bit(ModeReason::kControllerFault));
  return hold ? last_nominal_tau_n_ : Vector3::Zero();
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
  // The vessel's own clock at this step, in mission time: the sample's stamp plus the time since it
  // was received (lockstep: now_ns and received_ns are mission time already). A mode change is
  // stamped with it, so that a failsafe entered on a silent sensor is stamped when it was decided,
  // not with the last fresh sample's time.
  const double clock_s = sensor.valid ? t_s + static_cast<double>(now_ns - sensor.received_ns) * 1e-9 : step_t_s;
  report.sensor_seq = tick;
  report.sensor_plant_send_ns = sensor.plant_send_ns;
  report.stamp_s = step_t_s;
  report.eta = sensor.eta;
  report.nu = sensor.nu;

  const bool running = sensor.valid && sensor.mission_running && mission.valid && mission.state == 1;
  fill_neighbour_table(neighbours, mission, sensor.valid ? &sensor.eta : nullptr, t_s, now_ns, running, report);
  if (!running) {
    flying_ = false;
    enter(VesselMode::kWaiting, reason_bit(ModeReason::kNoMission), clock_s);
    return finish(report);
  }

  decide_checkpoint(t_s);
  std::uint32_t reasons = 0;
  const bool sensor_stale = now_ns - sensor.received_ns > config_.sensor_timeout_ns;  // lockstep: in mission time
  const bool sensor_ok = sensor_recovered(sensor_stale, now_ns);
  if (sensor_stale) reasons |= reason_bit(ModeReason::kSensorStale);
  if (!sensor_stale && !sensor_ok) reasons |= reason_bit(ModeReason::kRecovering);
  if (neighbour_lost(report, mission)) reasons |= reason_bit(ModeReason::kNeighbourLost);

  Vector3 tau = Vector3::Zero();
  if (sensor_ok) {
    tau = fly(sensor, mission, t_s, report);
    if (report.diagnostics.faults & kFatalControllerFaults) reasons |= reason_bit(ModeReason::kControllerFault);
  }
  if (!tau.allFinite()) {  // never reached (the law zeroes a non-finite output); never published either
    tau.setZero();
    reasons |= reason_bit(ModeReason::kControllerFault);
  }
  last_tau_n_ = tau;

  constexpr std::uint32_t kFailsafeReasons = reason_bit(ModeReason::kSensorStale) |
                                             reason_bit(ModeReason::kControllerFault) |
                                             reason_bit(ModeReason::kRecovering);
  const VesselMode mode = (reasons & kFailsafeReasons) ? VesselMode::kFailsafe
                                                       : (reasons ? VesselMode::kDegraded : VesselMode::kNominal);
  flying_ = mode != VesselMode::kFailsafe;
  tau = command_in_mode(mode, tau, reasons, sensor_stale ? now_ns - sensor.received_ns : 0);
  enter(mode, reasons, clock_s);
  report.publish_command = true;
  report.tau_n = tau;
  return finish(report);
}

StepReport& VesselExecutive::finish(StepReport& report) const noexcept {
  report.mode = mode_;
  report.mode_reasons = reasons_;
  report.theta_hat = controller_.theta_hat();
  report.saturated_steps = saturated_steps_;
  report.reentries = controller_.reentries();
  return report;
}

}  // namespace flotilla
