// MissionRunner: the run's outputs at the end (trajectory.csv, metrics.json, modes.csv; the
// journal removed once a completed mission is written).
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "gateway/app/mission_runner.hpp"

namespace flotilla::gateway {

namespace {

void set_metric(std::vector<Metric>& metrics, const std::string& name, double value) {
  for (Metric& m : metrics) {
    if (m.name == name) {
      m.values = {value};
      m.is_list = false;
      return;
    }
  }
  metrics.push_back(Metric{name, {value}, false, {}});
}

// metrics.json's lost_vessels: [{"vessel": i, "t_s": t, "cause": "..."}, ...]
std::string lost_vessels_json(const std::vector<LostVessel>& lost) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const LostVessel& l : lost) {
    out.push_back({{"vessel", l.vessel_id}, {"t_s", l.t_s}, {"cause", lost_cause_name(l.cause)}});
  }
  return out.dump();
}

}  // namespace

std::vector<Metric> MissionRunner::fleet_metrics(double sim_s, double wall_s) const {
  const FleetSnapshot& last = recorder_.latest();
  const TruthAssembler& truth = recorder_.assembler();
  std::vector<Metric> metrics = recorder_.run().metrics();
  set_metric(metrics, "sim_time_s", sim_s);
  set_metric(metrics, "wall_time_s", wall_s);
  set_metric(metrics, "realtime_factor", wall_s > 0.0 ? sim_s / wall_s : 0.0);
  set_metric(metrics, "mission_start_after_s",
             mission_start_ ? std::chrono::duration<double>(*mission_start_ - gateway_start_).count()
                            : std::numeric_limits<double>::quiet_NaN());
  set_metric(metrics, "control_ticks", last.valid ? static_cast<double>(last.seq) : 0.0);
  set_metric(metrics, "truth_ticks_recorded", static_cast<double>(recorder_.ticks_recorded()));
  set_metric(metrics, "truth_samples_missing", static_cast<double>(truth.samples_missing()));
  set_metric(metrics, "truth_ticks_incomplete", static_cast<double>(truth.ticks_incomplete()));
  set_metric(metrics, "rejected_samples_total", static_cast<double>(telemetry_.rejected_total()));
  set_metric(metrics, "overruns_total", static_cast<double>(telemetry_.overruns_total()));
  set_metric(metrics, "controller_faults_total", static_cast<double>(telemetry_.controller_faults_total()));
  set_metric(metrics, "telemetry_samples", static_cast<double>(telemetry_.samples()));
  set_metric(metrics, "nav_samples", static_cast<double>(nav_samples_));
  const auto [nav_mean, nav_max] = telemetry_.nav_delivered_per_s();
  set_metric(metrics, "nav_states_delivered_per_vessel_per_s", nav_mean);
  set_metric(metrics, "nav_states_delivered_per_vessel_per_s_max", nav_max);
  set_metric(metrics, "mode_transitions", static_cast<double>(telemetry_.transitions().size()));
  set_metric(metrics, "mode_transitions_missed", static_cast<double>(telemetry_.transitions_missed()));
  set_metric(metrics, "vessel_restarts_seen", static_cast<double>(telemetry_.restarts()));
  set_metric(metrics, "gateway_rejoins", static_cast<double>(rejoins_));
  // Actuators and losses (plant/README.md): commands beyond the thrusters' limits, vessels lost.
  set_metric(metrics, "vessels_lost", static_cast<double>(recorder_.lost_vessels().size()));
  metrics.push_back(Metric{"commands_saturated", recorder_.commands_saturated(), true, {}});
  return metrics;
}

std::vector<std::pair<std::string, std::string>> MissionRunner::run_info(EndReason reason) const {
  std::vector<std::pair<std::string, std::string>> info = {
      {"clock", config_.lockstep ? "lockstep" : "realtime"},
      {"transport", settings_.transport_name},
      {"domain", std::to_string(config_.fleet.domain_id)},
      {"scenario_file", config_.scenario_file},
      {"complete", reason == EndReason::kCompleted ? "true" : "false"},
      {"end", end_reason_name(reason)},
      {"control_rate_hz", std::to_string(config_.control_rate_hz)},
      {"vessels", std::to_string(vessel_count_)}};
  std::string overrides;
  for (const auto& o : settings_.overrides) overrides += (overrides.empty() ? "" : "; ") + o;
  if (!overrides.empty()) info.emplace_back("overrides", overrides);
  return info;
}

bool MissionRunner::write_outputs(EndReason reason, bool& checks_pass) {
  const double wall_s =
      mission_start_ && mission_end_ ? std::chrono::duration<double>(*mission_end_ - *mission_start_).count() : 0.0;
  const double sim_s = recorder_.latest().valid ? recorder_.latest().t_s : 0.0;
  const std::vector<Metric> metrics = fleet_metrics(sim_s, wall_s);
  for (const LostVessel& l : recorder_.lost_vessels()) {
    spdlog::error("vessel {} lost at t = {:.3f} s: {}", l.vessel_id, l.t_s, lost_cause_name(l.cause));
  }
  const std::vector<CheckResult> checks = evaluate_checks(metrics, config_.fleet_checks, config_.duration_s);
  checks_pass = std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.pass; });

  telemetry_csv_.flush();
  bool ok = static_cast<bool>(telemetry_csv_);
  telemetry_csv_.close();
  if (!ok) spdlog::error("{}/telemetry.csv: write failed", settings_.out_dir);
  std::string error;
  const std::string dir = settings_.out_dir + "/";
  if (!recorder_.run().write_trajectory_csv(dir + "trajectory.csv", error) ||
      !telemetry_.write_modes_csv(dir + "modes.csv", error) ||
      !write_metrics_json(dir + "metrics.json", config_.scenario_name, run_info(reason), metrics, checks, error,
                          {{"lost_vessels", lost_vessels_json(recorder_.lost_vessels())}})) {
    spdlog::error("{}", error);
    ok = false;
  }
  if (!ok) return false;
  if (reason == EndReason::kCompleted && journal_.is_open()) {
    // The record is whole in the outputs now; a restarted gateway has nothing left to rejoin.
    journal_.close();
    std::error_code ignored;
    std::filesystem::remove(settings_.journal_path, ignored);
  }
  log_summary(reason, sim_s, wall_s, checks, checks_pass);
  return true;
}

void MissionRunner::log_summary(EndReason reason, double sim_s, double wall_s, const std::vector<CheckResult>& checks,
                                bool checks_pass) const {
  spdlog::info(
      "wrote {}/{{trajectory.csv, metrics.json, telemetry.csv, modes.csv}}: {} sample times, {} telemetry samples, "
      "{} mode transitions, {} truth samples missing",
      settings_.out_dir, recorder_.sample_times_recorded(), telemetry_.samples(), telemetry_.transitions().size(),
      recorder_.assembler().samples_missing());
  if (reason == EndReason::kCompleted) {
    spdlog::info("mission complete: {:.1f} s simulated in {:.2f} s wall ({:.2f}x real time); checks {}", sim_s, wall_s,
                 wall_s > 0.0 ? sim_s / wall_s : 0.0, checks_pass ? "passed" : "FAILED");
  } else {
    spdlog::warn("mission incomplete ({}): {:.1f} of {:.1f} s recorded; partial outputs written",
                 end_reason_name(reason), sim_s, config_.duration_s);
  }
  for (const CheckResult& c : checks) {
    if (!c.pass) spdlog::warn("check failed: {} {}{}", c.metric, c.bound, c.note.empty() ? "" : " (" + c.note + ")");
    if (!c.applicable) spdlog::info("check {} {}: {}", c.metric, c.bound, c.note);
  }
}

}  // namespace flotilla::gateway
