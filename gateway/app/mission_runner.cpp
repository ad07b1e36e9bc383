#include "gateway/app/mission_runner.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/results/json_text.hpp"
#include "common/results/run_recorder.hpp"
#include "gateway/comms/formation_command.hpp"

namespace flotilla::gateway {

namespace {

constexpr double kWaitSliceS = 0.1;          // longest sleep of the loop between checks
constexpr double kStatusPeriodS = 1.0;       // status and waiting lines, wall time
constexpr double kRealtimeGraceS = 10.0;     // real time: give up duration + this after the start
constexpr double kLockstepStallMinS = 30.0;  // lockstep: give up when no tick completes this long
constexpr double kStopLingerS = 0.3;         // keep the stopped command served before leaving

std::int64_t monotonic_ns(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
std::chrono::steady_clock::time_point from_monotonic_ns(std::int64_t ns) {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}

// Cuts a text file after its last newline (a line torn by the previous gateway's death); false
// with the reason if it cannot. A missing file is fine.
bool cut_torn_line(const std::string& path, std::string& error) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return true;
  std::ifstream file(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (!file.eof() && file.fail()) {
    error = path + ": cannot read";
    return false;
  }
  const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (keep == text.size()) return true;
  std::filesystem::resize_file(path, keep, ec);
  if (ec) error = path + ": cannot cut its torn last line: " + ec.message();
  return !ec;
}

void set_metric(std::vector<Metric>& metrics, const std::string& name, double value) {
  for (Metric& m : metrics) {
    if (m.name == name) {
      m.values = {value};
      m.is_list = false;
      return;
    }
  }
  metrics.push_back(Metric{name, {value}, false});
}

}  // namespace

const char* end_reason_name(EndReason reason) {
  switch (reason) {
    case EndReason::kCompleted:
      return "completed";
    case EndReason::kInterrupted:
      return "interrupted";
    case EndReason::kStartupTimeout:
      return "startup timeout";
    case EndReason::kMissionTimeout:
      return "mission timeout";
    case EndReason::kStalled:
      return "stalled";
    case EndReason::kOutputError:
      return "output error";
  }
  return "?";
}

MissionRunner::MissionRunner(const Scenario& scenario, const RunSettings& settings,
                             const std::atomic<bool>& stop_requested, Clock::time_point gateway_start)
    : scenario_(scenario),
      settings_(settings),
      stop_requested_(stop_requested),
      gateway_start_(gateway_start),
      vessel_count_(static_cast<int>(scenario.vessels.size())),
      recorder_(scenario),
      telemetry_(vessel_count_),
      startup_(vessel_count_),
      nav_(scenario.vessels.size()) {}

bool MissionRunner::open_outputs(std::string& error) {
  const std::string path = settings_.out_dir + "/telemetry.csv";
  const JournalMission mission{vessel_count_, recorder_.schedule().final_seq, scenario_.firmware.control_rate_hz};
  if (settings_.rejoin) {
    JournalContent journal;
    std::string why;
    const JournalRead read = read_journal(settings_.journal_path, mission, journal, why);
    if (read == JournalRead::kBad) {
      error = why;
      return false;
    }
    if (read == JournalRead::kOk && journal.start) {
      if (!cut_torn_line(path, error) || !resume_from(journal, error)) return false;
      telemetry_csv_.open(path, std::ios::app);
      if (!telemetry_csv_) {
        error = path + ": cannot open for appending";
        return false;
      }
      return true;
    }
    spdlog::warn("--rejoin: {} {}; starting the mission afresh", settings_.journal_path,
                 read == JournalRead::kMissing ? "does not exist" : "ends before the mission started");
  }
  telemetry_csv_.open(path);
  if (!telemetry_csv_) {
    error = path + ": cannot open for writing";
    return false;
  }
  telemetry_csv_ << kTelemetryHeader << '\n';
  return settings_.journal_path.empty() || journal_.create(settings_.journal_path, mission, error);
}

bool MissionRunner::resume_from(const JournalContent& journal, std::string& error) {
  if (!journal_.reopen(settings_.journal_path, journal.valid_bytes, error)) return false;
  for (const VesselTruth& t : journal.truth) {
    startup_.note_truth(t.vessel_id);
    recorder_.add_truth(t);
  }
  recorder_.process();
  for (const TelemetryRecord& r : journal.telemetry) telemetry_.add(r);
  epoch_ = journal.start->epoch;
  gateway_start_ = from_monotonic_ns(journal.start->gateway_start_ns);
  mission_start_ = from_monotonic_ns(journal.start->mission_start_ns);
  rejoins_ = journal.rejoins_ns.size() + 1;
  rejoined_ = true;
  journal_.add_rejoin(monotonic_ns(Clock::now()));
  flush_journal();
  const FleetSnapshot& last = recorder_.latest();
  spdlog::info(
      "rejoining the mission of epoch {} from {}: {} truth samples (record up to t = {:.2f} s), {} telemetry samples"
      "{}; mission started {:.2f} s ago",
      epoch_, settings_.journal_path, journal.truth.size(), last.valid ? last.t_s : 0.0, journal.telemetry.size(),
      journal.damaged_bytes > 0 ? ", " + std::to_string(journal.damaged_bytes) + " torn bytes at its end dropped" : "",
      seconds_since(*mission_start_));
  return true;
}

double MissionRunner::seconds_since(Clock::time_point t0) const {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void MissionRunner::publish(std::uint8_t mission_state) {
  ++epoch_;
  if (!comms_->publish(make_formation_command(scenario_, epoch_, mission_state))) {
    spdlog::error("cannot publish the formation command (epoch {})", epoch_);
  }
}

void MissionRunner::republish_running() {
  if (!comms_->publish(make_formation_command(scenario_, epoch_, msg::kMissionRunning))) {
    spdlog::error("cannot publish the formation command (epoch {})", epoch_);
  }
}

void MissionRunner::drain() {
  truth_batch_.clear();
  comms_->take_truth(truth_batch_);
  for (const VesselTruth& t : truth_batch_) {
    startup_.note_truth(t.vessel_id);
    recorder_.add_truth(t);
    journal_.add(t);
  }
  telemetry_batch_.clear();
  comms_->take_telemetry(telemetry_batch_);
  for (const TelemetryRecord& r : telemetry_batch_) {
    if (!telemetry_.add(r)) continue;
    startup_.note_telemetry(r.vessel_id, r.neighbour_count);
    telemetry_csv_ << telemetry_csv_row(r);
    journal_.add(r);
  }
  if (!telemetry_batch_.empty()) telemetry_csv_.flush();  // whole lines on disk, should this gateway be lost
  nav_batch_.clear();
  comms_->take_nav(nav_batch_);
  for (const NavRecord& n : nav_batch_) {
    if (n.vessel_id < 1 || n.vessel_id > vessel_count_) continue;
    ++nav_samples_;
    nav_[static_cast<std::size_t>(n.vessel_id - 1)] = n;
  }
  recorder_.process();
  flush_journal();
}

void MissionRunner::flush_journal() {
  std::string error;
  if (journal_.is_open() && !journal_.flush(error)) {
    spdlog::error("{}; the journal is closed (a gateway restarted now could not rejoin)", error);
    journal_.close();
  }
}

void MissionRunner::print_status() const {
  const FleetSnapshot& now = recorder_.latest();
  std::string modes;
  for (int id = 1; id <= vessel_count_; ++id) {
    const auto& nav = nav_[static_cast<std::size_t>(id - 1)];
    const auto& tel = telemetry_.latest(id);
    char letter = '-';
    if (nav && (!tel || nav->stamp_s >= tel->stamp_s))
      letter = mode_letter(nav->mode);
    else if (tel)
      letter = mode_letter(tel->mode);
    if (id > 1) modes += ' ';
    modes += letter;
  }
  char line[256];
  if (now.valid) {
    std::snprintf(line, sizeof(line),
                  "[gateway] t %5.1f/%.1f s | min dist %.2f m | max pos err %.3f m | modes %s | rejected %llu", now.t_s,
                  scenario_.duration_s, now.min_distance_m, now.max_pos_error_m, modes.c_str(),
                  static_cast<unsigned long long>(telemetry_.rejected_total()));
    if (now.lost > 0) {
      const std::size_t used = std::strlen(line);
      std::snprintf(line + used, sizeof(line) - used, " | LOST %d", now.lost);
    }
  } else {
    std::snprintf(line, sizeof(line),
                  "[gateway] t   -.-/%.1f s | min dist - m | max pos err - m | modes %s | rejected %llu",
                  scenario_.duration_s, modes.c_str(), static_cast<unsigned long long>(telemetry_.rejected_total()));
  }
  std::printf("%s\n", line);
  std::fflush(stdout);
}

int MissionRunner::run(GatewayComms& comms) {
  comms_ = &comms;
  EndReason reason = EndReason::kCompleted;

  if (rejoined_) {
    // The fleet kept its mission while the gateway was gone: serve the same command again.
    republish_running();
    spdlog::info("mission rejoined (epoch {}, {} clock, domain {}, transport {}), {:.2f} s after its start",
                 epoch_, settings_.lockstep ? "lockstep" : "realtime", settings_.domain_id, settings_.transport_name,
                 seconds_since(*mission_start_));
  } else {
    // 1. The mission, waiting: vessels that join now (or later: transient local) learn it.
    publish(msg::kMissionWaiting);
    spdlog::info("mission published: {} vessels, {:.1f} s, control {:g} Hz, {} clock, domain {}, transport {}",
                 vessel_count_, scenario_.duration_s, scenario_.firmware.control_rate_hz,
                 settings_.lockstep ? "lockstep" : "realtime", settings_.domain_id, settings_.transport_name);

    // 2. Wait for the fleet.
    Clock::time_point next_line = Clock::now();
    while (true) {
      if (stop_requested_.load()) {
        reason = EndReason::kInterrupted;
        break;
      }
      comms_->wait(kWaitSliceS);
      drain();
      if (startup_.fleet_up()) break;
      if (Clock::now() >= next_line) {
        std::printf("[gateway] waiting: %s\n", startup_.progress().c_str());
        std::fflush(stdout);
        next_line = Clock::now() + std::chrono::milliseconds(1000);
      }
      if (seconds_since(gateway_start_) > scenario_.fleet.startup_timeout_s) {
        spdlog::error("fleet not up within fleet.startup_timeout_s = {:g} s: {}", scenario_.fleet.startup_timeout_s,
                      startup_.missing());
        reason = EndReason::kStartupTimeout;
        break;
      }
    }
    if (reason == EndReason::kCompleted) {
      std::printf("[gateway] waiting: %s\n", startup_.progress().c_str());
      std::fflush(stdout);
      publish(msg::kMissionRunning);
      mission_start_ = Clock::now();
      journal_.add_start(JournalStart{epoch_, monotonic_ns(gateway_start_), monotonic_ns(*mission_start_)});
      flush_journal();
      spdlog::info("mission started, {:.2f} s after gateway start", seconds_since(gateway_start_));
    }
  }

  // 3. Record until the final tick is complete.
  if (reason == EndReason::kCompleted) {
    reason = record_mission();
    mission_end_ = Clock::now();
    print_status();
  }

  // 4. Stop the fleet; keep serving the command briefly while the last telemetry comes in.
  publish(msg::kMissionStopped);
  const Clock::time_point stop_published = Clock::now();
  spdlog::info("mission stopped ({}), epoch {}", end_reason_name(reason), epoch_);
  while (seconds_since(stop_published) < kStopLingerS) {
    comms_->wait(0.05);
    drain();
  }

  bool checks_pass = false;
  if (!write_outputs(reason, checks_pass)) return 1;
  return reason == EndReason::kCompleted && checks_pass ? 0 : 1;
}

EndReason MissionRunner::record_mission() {
  const double stall_limit_s = std::max(kLockstepStallMinS, 4.0e-3 * scenario_.fleet.lockstep_timeout_ms);
  const double realtime_limit_s = scenario_.duration_s + kRealtimeGraceS;
  Clock::time_point last_progress = Clock::now();
  std::uint64_t last_ticks = recorder_.ticks_recorded();
  Clock::time_point next_line = Clock::now() + std::chrono::milliseconds(rejoined_ ? 0 : 1000);
  while (true) {
    if (stop_requested_.load()) return EndReason::kInterrupted;
    comms_->wait(kWaitSliceS);
    drain();
    if (recorder_.complete()) return EndReason::kCompleted;
    if (recorder_.ticks_recorded() != last_ticks) {
      last_ticks = recorder_.ticks_recorded();
      last_progress = Clock::now();
    }
    if (!settings_.lockstep && seconds_since(*mission_start_) > realtime_limit_s) {
      spdlog::error("the final tick ({}) was not complete {:g} s after the start; giving up",
                    recorder_.schedule().final_seq, realtime_limit_s);
      return EndReason::kMissionTimeout;
    }
    if (settings_.lockstep && seconds_since(last_progress) > stall_limit_s) {
      spdlog::error("no control tick completed for {:g} s (lockstep stalled); giving up", stall_limit_s);
      return EndReason::kStalled;
    }
    if (Clock::now() >= next_line) {
      print_status();
      republish_running();
      next_line = Clock::now() + std::chrono::milliseconds(1000);
    }
  }
}

bool MissionRunner::write_outputs(EndReason reason, bool& checks_pass) {
  const bool complete = reason == EndReason::kCompleted;
  const double wall_s =
      mission_start_ && mission_end_ ? std::chrono::duration<double>(*mission_end_ - *mission_start_).count() : 0.0;
  const FleetSnapshot& last = recorder_.latest();
  const double sim_s = last.valid ? last.t_s : 0.0;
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
  set_metric(metrics, "mode_transitions", static_cast<double>(telemetry_.transitions().size()));
  set_metric(metrics, "mode_transitions_missed", static_cast<double>(telemetry_.transitions_missed()));
  set_metric(metrics, "vessel_restarts_seen", static_cast<double>(telemetry_.restarts()));
  set_metric(metrics, "gateway_rejoins", static_cast<double>(rejoins_));
  // Actuators and losses (plant/README.md): commands beyond the thrusters' limits, vessels lost.
  const std::vector<LostVessel>& lost = recorder_.lost_vessels();
  set_metric(metrics, "vessels_lost", static_cast<double>(lost.size()));
  metrics.push_back(Metric{"commands_saturated", recorder_.commands_saturated(), true});
  std::string lost_json = "[";
  for (std::size_t k = 0; k < lost.size(); ++k) {
    lost_json += (k ? ", " : "") + std::string("{\"vessel\": ") + std::to_string(lost[k].vessel_id) +
                 ", \"t_s\": " + json_number(lost[k].t_s) + ", \"cause\": " +
                 json_string(lost_cause_name(lost[k].cause)) + "}";
    spdlog::error("vessel {} lost at t = {:.3f} s: {}", lost[k].vessel_id, lost[k].t_s, lost_cause_name(lost[k].cause));
  }
  lost_json += "]";
  const std::vector<CheckResult> checks = evaluate_checks(metrics, scenario_.fleet_checks);
  checks_pass = std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.pass; });

  std::vector<std::pair<std::string, std::string>> info = {
      {"clock", settings_.lockstep ? "lockstep" : "realtime"},
      {"transport", settings_.transport_name},
      {"domain", std::to_string(settings_.domain_id)},
      {"scenario_file", scenario_.source_path},
      {"complete", complete ? "true" : "false"},
      {"end", end_reason_name(reason)},
      {"control_rate_hz", std::to_string(scenario_.firmware.control_rate_hz)},
      {"vessels", std::to_string(vessel_count_)}};
  std::string overrides;
  for (const auto& o : settings_.overrides) overrides += (overrides.empty() ? "" : "; ") + o;
  if (!overrides.empty()) info.emplace_back("overrides", overrides);

  telemetry_csv_.flush();
  bool ok = static_cast<bool>(telemetry_csv_);
  telemetry_csv_.close();
  if (!ok) spdlog::error("{}/telemetry.csv: write failed", settings_.out_dir);
  std::string error;
  const std::string dir = settings_.out_dir + "/";
  if (!recorder_.run().write_trajectory_csv(dir + "trajectory.csv", error) ||
      !telemetry_.write_modes_csv(dir + "modes.csv", error) ||
      !write_metrics_json(dir + "metrics.json", scenario_.name, info, metrics, checks, error,
                          {{"lost_vessels", lost_json}})) {
    spdlog::error("{}", error);
    ok = false;
  }
  if (!ok) return false;
  if (complete && journal_.is_open()) {
    // The record is whole in the outputs now; a restarted gateway has nothing left to rejoin.
    journal_.close();
    std::error_code ignored;
    std::filesystem::remove(settings_.journal_path, ignored);
  }

  spdlog::info(
      "wrote {}{{trajectory.csv, metrics.json, telemetry.csv, modes.csv}}: {} sample times, {} telemetry samples, "
      "{} mode transitions, {} truth samples missing",
      dir, recorder_.sample_times_recorded(), telemetry_.samples(), telemetry_.transitions().size(),
      truth.samples_missing());
  if (complete) {
    spdlog::info("mission complete: {:.1f} s simulated in {:.2f} s wall ({:.2f}x real time); checks {}", sim_s, wall_s,
                 wall_s > 0.0 ? sim_s / wall_s : 0.0, checks_pass ? "passed" : "FAILED");
  } else {
    spdlog::warn("mission incomplete ({}): {:.1f} of {:.1f} s recorded; partial outputs written",
                 end_reason_name(reason), sim_s, scenario_.duration_s);
  }
  for (const CheckResult& c : checks) {
    if (!c.pass) spdlog::warn("check failed: {} {}", c.metric, c.bound);
  }
  return true;
}

}  // namespace flotilla::gateway
