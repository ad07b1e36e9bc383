#include "gateway/recording/telemetry_log.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <limits>

namespace flotilla::gateway {

std::string mode_name(std::uint8_t mode) {
  switch (mode) {
    case 0:
      return "waiting";
    case 1:
      return "nominal";
    case 2:
      return "degraded";
    case 3:
      return "failsafe";
    default:
      return "mode_" + std::to_string(static_cast<unsigned>(mode));
  }
}

char mode_letter(std::uint8_t mode) {
  switch (mode) {
    case 0:
      return 'W';
    case 1:
      return 'N';
    case 2:
      return 'D';
    case 3:
      return 'F';
    default:
      return '?';
  }
}

std::string telemetry_csv_row(const TelemetryRecord& r) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "%.6f,%" PRId32 ",%s,%" PRIu64 ",%" PRIu64 ",%.3f,%.3f,%.3f,%u,%" PRIu64 ",%" PRIu64 ",%" PRIu64
                ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu32 ",%d,%d,%u,%" PRIu64 ",%" PRIu32 ",%.3f,%.6g,%" PRIu64
                ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 "\n",
                r.stamp_s, r.vessel_id, mode_name(r.mode).c_str(), r.cycles, r.overruns, r.wakeup_latency_max_us,
                r.compute_mean_us, r.compute_max_us, static_cast<unsigned>(r.neighbour_count), r.rejected_non_finite,
                r.rejected_bad_id, r.rejected_bad_stamp, r.rejected_impossible, r.rejected_out_of_order,
                r.accepted_samples, r.controller_faults, static_cast<int>(r.rt_fifo_priority), (r.rt_granted & 1) ? 1 : 0,
                static_cast<unsigned>(r.obstacle_count), r.saturated_steps, r.reentries, r.reentry_left_s,
                r.theta_hat_norm, r.rejected_repeated, r.rejected_outside_window, r.rejected_mission_refused,
                r.nav_states_delivered);
  return line;
}

TelemetryLog::TelemetryLog(int vessel_count)
    : vessel_count_(std::max(vessel_count, 1)), vessels_(static_cast<std::size_t>(vessel_count_)) {}

bool TelemetryLog::add(const TelemetryRecord& record) {
  if (record.vessel_id < 1 || record.vessel_id > vessel_count_) return false;
  PerVessel& v = vessels_[static_cast<std::size_t>(record.vessel_id - 1)];
  ++samples_;

  if (v.latest && (record.seq < v.latest->seq || record.transition_count < v.latest->transition_count ||
                   record.cycles < v.latest->cycles)) {
    // The vessel restarted: keep what its earlier run counted, start its transitions afresh.
    ++restarts_;
    v.carried_rejected += v.latest->rejected_total();
    v.carried_overruns += v.latest->overruns;
    v.carried_faults += v.latest->controller_faults;
    v.carried_cycles += v.latest->cycles;
    v.next_transition = 0;
    v.first_running.reset();
  }
  if (!v.first_running && record.mode != 0 && record.stamp_s > 0.0) v.first_running = record;  // 0: waiting

  const std::uint32_t recent = std::min<std::uint32_t>(
      std::min<std::uint32_t>(record.recent_transition_count, static_cast<std::uint32_t>(kMaxRecentTransitions)),
      record.transition_count);
  const std::uint32_t first = record.transition_count - recent;  // index of recent_transitions[0]
  if (first > v.next_transition) transitions_missed_ += first - v.next_transition;
  for (std::uint32_t k = 0; k < recent; ++k) {
    const std::uint32_t index = first + k;
    if (index < v.next_transition) continue;  // already logged
    transitions_.push_back(ModeLogEntry{record.vessel_id, index, record.recent_transitions[k]});
  }
  v.next_transition = std::max(v.next_transition, record.transition_count);
  v.latest = record;
  return true;
}

const std::optional<TelemetryRecord>& TelemetryLog::latest(std::int32_t vessel_id) const {
  static const std::optional<TelemetryRecord> none;
  if (vessel_id < 1 || vessel_id > vessel_count_) return none;
  return vessels_[static_cast<std::size_t>(vessel_id - 1)].latest;
}

std::uint64_t TelemetryLog::rejected_total() const {
  std::uint64_t sum = 0;
  for (const PerVessel& v : vessels_) sum += v.carried_rejected + (v.latest ? v.latest->rejected_total() : 0);
  return sum;
}
std::pair<double, double> TelemetryLog::nav_delivered_per_s() const {
  double sum = 0.0, largest = std::numeric_limits<double>::quiet_NaN();
  int counted = 0;
  for (const PerVessel& v : vessels_) {
    if (!v.first_running || !v.latest || v.latest->stamp_s <= v.first_running->stamp_s) continue;
    const double rate = static_cast<double>(v.latest->nav_states_delivered - v.first_running->nav_states_delivered) /
                        (v.latest->stamp_s - v.first_running->stamp_s);
    sum += rate;
    largest = counted == 0 ? rate : std::max(largest, rate);
    ++counted;
  }
  return {counted > 0 ? sum / counted : std::numeric_limits<double>::quiet_NaN(), largest};
}

std::uint64_t TelemetryLog::overruns_total() const {
  std::uint64_t sum = 0;
  for (const PerVessel& v : vessels_) sum += v.carried_overruns + (v.latest ? v.latest->overruns : 0);
  return sum;
}
std::uint64_t TelemetryLog::controller_faults_total() const {
  std::uint64_t sum = 0;
  for (const PerVessel& v : vessels_) sum += v.carried_faults + (v.latest ? v.latest->controller_faults : 0);
  return sum;
}
std::uint64_t TelemetryLog::cycles_total() const {
  std::uint64_t sum = 0;
  for (const PerVessel& v : vessels_) sum += v.carried_cycles + (v.latest ? v.latest->cycles : 0);
  return sum;
}

bool TelemetryLog::write_modes_csv(const std::string& path, std::string& error) const {
  std::vector<ModeLogEntry> sorted = transitions_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const ModeLogEntry& a, const ModeLogEntry& b) {
    if (a.transition.stamp_s != b.transition.stamp_s) return a.transition.stamp_s < b.transition.stamp_s;
    return a.vessel < b.vessel;
  });
  std::ofstream file(path);
  if (!file) {
    error = path + ": cannot open for writing";
    return false;
  }
  file << kModesHeader << '\n';
  char line[160];
  for (const ModeLogEntry& e : sorted) {
    std::snprintf(line, sizeof(line), "%.6f,%" PRId32 ",%s,%s,%" PRIu32 "\n", e.transition.stamp_s, e.vessel,
                  mode_name(e.transition.from_mode).c_str(), mode_name(e.transition.to_mode).c_str(),
                  e.transition.reason);
    file << line;
  }
  if (!file) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace flotilla::gateway
