// MissionRunner: the status line on stdout and the status channel (--status-out), about once a
// second and at every change of the mission's state (status_report.hpp).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "gateway/app/mission_runner.hpp"

namespace flotilla::gateway {

// Per vessel, the mode of the freshest of its NavState and Telemetry (-1: neither heard).
std::vector<int> MissionRunner::fleet_modes() const {
  std::vector<int> modes;
  modes.reserve(static_cast<std::size_t>(vessel_count_));
  for (int id = 1; id <= vessel_count_; ++id) {
    const auto& nav = nav_[static_cast<std::size_t>(id - 1)];
    const auto& tel = telemetry_.latest(id);
    if (nav && (!tel || nav->stamp_s >= tel->stamp_s))
      modes.push_back(nav->mode);
    else if (tel)
      modes.push_back(tel->mode);
    else
      modes.push_back(-1);
  }
  return modes;
}

StatusReport MissionRunner::status_report() const {
  StatusReport r;
  r.t_monotonic_s = monotonic_now_s();
  r.state = phase_;
  r.epoch = epoch_;
  r.duration_s = config_.duration_s;
  r.vessel_count = vessel_count_;
  const FleetSnapshot& now = recorder_.latest();
  if (now.valid) {
    r.mission_time_s = now.t_s;
    if (mission_start_ && now.t_s > 0.5 && phase_ == MissionPhase::kRunning) {  // a pace to go by
      const double wall_s = seconds_since(*mission_start_);
      r.wall_left_s = (config_.duration_s - now.t_s) * wall_s / now.t_s;
    }
    r.min_distance_m = now.min_distance_m;
    r.max_pos_error_m = now.max_pos_error_m;
    r.watchdog_tripped = now.watchdog_tripped;
  }
  r.vessels_lost = static_cast<int>(recorder_.lost_vessels().size());
  r.vessels_heard = startup_.vessels_heard();
  r.vessels_up = startup_.vessels_up();
  r.plant_up = startup_.plant_up();
  r.modes = fleet_modes();
  r.rejected_total = telemetry_.rejected_total();
  if (end_reason_) r.end = end_reason_name(*end_reason_);
  return r;
}

void MissionRunner::emit_status() {
  if (!status_.is_open()) return;
  std::string error;
  if (!status_.write(status_report(), error)) spdlog::error("{}", error);
}

void MissionRunner::enter(MissionPhase phase) {
  phase_ = phase;
  emit_status();
}

void MissionRunner::print_status() {
  const StatusReport report = status_report();
  std::printf("%s\n", status_text_line(report).c_str());
  std::fflush(stdout);
  std::string error;
  if (status_.is_open() && !status_.write(report, error)) spdlog::error("{}", error);
}

void MissionRunner::print_waiting() {
  std::printf("[gateway] waiting: %s\n", startup_.progress().c_str());
  std::fflush(stdout);
  emit_status();
}

void MissionRunner::report_done(int exit_code, const std::string& end) {
  phase_ = MissionPhase::kDone;
  if (!status_.is_open()) return;
  StatusReport report = status_report();
  if (!end.empty()) report.end = end;
  report.exit_code = exit_code;
  std::string error;
  if (!status_.write(report, error)) spdlog::error("{}", error);
  status_.close();
}

}  // namespace flotilla::gateway
