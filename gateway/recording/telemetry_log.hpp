// What the gateway keeps of the vessels' Telemetry: the newest sample per vessel, the rows of
// telemetry.csv (one per sample) and the mode transitions of modes.csv, each transition once.
// Telemetry.transition_count is a vessel's running total of transitions and
// recent_transitions[0..recent_transition_count) the newest of them, oldest first, so transition
// j (0-based) of vessel v is logged the first time a sample carries it. A vessel whose counters
// go backwards has restarted: its earlier counters are carried into the fleet totals and its
// transitions are counted afresh. Pure (no Fast DDS).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/fleet_capacity.hpp"

namespace flotilla::gateway {

inline constexpr std::size_t kMaxRecentTransitions = 8;

struct ModeTransitionRecord {
  double stamp_s = 0.0;
  std::uint8_t from_mode = 0;
  std::uint8_t to_mode = 0;
  std::uint32_t reason = 0;  // bit set (firmware/README.md)
};

// The fields of a Telemetry sample that the gateway records.
struct TelemetryRecord {
  std::int32_t vessel_id = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::uint8_t mode = 0;
  std::uint32_t mode_reasons = 0;
  std::uint32_t transition_count = 0;
  std::uint16_t recent_transition_count = 0;
  std::array<ModeTransitionRecord, kMaxRecentTransitions> recent_transitions{};
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  double wakeup_latency_max_us = 0.0;
  double compute_mean_us = 0.0;
  double compute_max_us = 0.0;
  std::uint16_t neighbour_count = 0;
  std::uint16_t obstacle_count = 0;  // silent neighbours kept as obstacles
  std::array<std::int32_t, kMaxVessels - 1> neighbour_ids{};  // the first neighbour_count: the vessels it hears
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_bad_id = 0;
  std::uint64_t rejected_bad_stamp = 0;
  std::uint64_t rejected_impossible = 0;
  std::uint64_t rejected_out_of_order = 0;
  std::uint64_t rejected_repeated = 0;         // the last accepted sequence again
  std::uint64_t rejected_outside_window = 0;   // outside the vessel's clock window, or beyond the mission
  std::uint64_t rejected_mission_refused = 0;  // FormationCommands refused (epoch reused, count or duration contradicted)
  std::uint64_t accepted_samples = 0;
  std::uint64_t nav_states_delivered = 0;
  std::uint32_t controller_faults = 0;
  std::uint8_t rt_granted = 0;        // the control thread's real-time grant bits (idl Telemetry)
  std::int16_t rt_fifo_priority = 0;  // 0: normal scheduling
  std::uint64_t saturated_steps = 0;  // steps whose tau the firmware saturated, since the vessel started
  std::uint32_t reentries = 0;        // shaped re-entries since the vessel started
  double reentry_left_s = 0.0;        // > 0: re-entering
  double theta_hat_norm = 0.0;        // |Theta_hat|: wind-up shows here
  std::uint32_t mission_epoch = 0;    // of the FormationCommand the vessel holds (0: none yet)
  bool sensor_heard = false;          // a SensorState from the plant accepted since the vessel started

  std::uint64_t rejected_total() const {
    return rejected_non_finite + rejected_bad_id + rejected_bad_stamp + rejected_impossible + rejected_out_of_order +
           rejected_repeated + rejected_outside_window + rejected_mission_refused;
  }
};

struct ModeLogEntry {
  std::int32_t vessel = 0;
  std::uint32_t index = 0;  // 0-based transition number of that vessel (of its current run)
  ModeTransitionRecord transition;
};

// "waiting", "nominal", "degraded", "failsafe"; "mode_<n>" for an unknown value.
std::string mode_name(std::uint8_t mode);
// One letter for the status line: W N D F, '?' unknown.
char mode_letter(std::uint8_t mode);

inline constexpr const char* kTelemetryHeader =
    "t_s,vessel,mode,cycles,overruns,wakeup_latency_max_us,compute_mean_us,compute_max_us,neighbour_count,"
    "rejected_non_finite,rejected_bad_id,rejected_bad_stamp,rejected_impossible,rejected_out_of_order,"
    "accepted_samples,controller_faults,rt_fifo_priority,rt_memory_locked,obstacle_count,saturated_steps,reentries,"
    "reentry_left_s,theta_hat_norm,rejected_repeated,rejected_outside_window,rejected_mission_refused,"
    "nav_states_delivered";
inline constexpr const char* kModesHeader = "t_s,vessel,from_mode,to_mode,reason";

// A telemetry.csv line (with the newline) for one sample.
std::string telemetry_csv_row(const TelemetryRecord& record);

class TelemetryLog {
 public:
  explicit TelemetryLog(int vessel_count);

  // Records one sample; false (and ignored) if its vessel id is outside 1..N.
  bool add(const TelemetryRecord& record);

  const std::optional<TelemetryRecord>& latest(std::int32_t vessel_id) const;
  int vessel_count() const { return vessel_count_; }
  std::uint64_t samples() const { return samples_; }

  // Transitions in arrival order, each once.
  const std::vector<ModeLogEntry>& transitions() const { return transitions_; }
  // Transitions that were counted by a vessel but fell out of recent_transitions unseen.
  std::uint64_t transitions_missed() const { return transitions_missed_; }
  std::uint64_t restarts() const { return restarts_; }

  // Fleet totals over the newest sample of every vessel (plus earlier runs of restarted vessels).
  std::uint64_t rejected_total() const;
  std::uint64_t overruns_total() const;
  std::uint64_t controller_faults_total() const;
  std::uint64_t cycles_total() const;
  // Other vessels' NavStates the middleware delivered to a vessel per second of mission time,
  // between its first and its newest Telemetry of the running mission (a restarted vessel from
  // its restart on; one without two such samples is left out): the mean and the largest over the
  // vessels; NaN if none.
  std::pair<double, double> nav_delivered_per_s() const;

  // modes.csv: header, then the transitions ordered by (t_s, vessel, index).
  bool write_modes_csv(const std::string& path, std::string& error) const;

 private:
  struct PerVessel {
    std::optional<TelemetryRecord> latest;
    std::uint32_t next_transition = 0;  // transitions [0, next) are logged or missed
    std::uint64_t carried_rejected = 0, carried_overruns = 0, carried_faults = 0, carried_cycles = 0;
    std::optional<TelemetryRecord> first_running;  // the first sample out of waiting (since a restart)
  };
  int vessel_count_;
  std::vector<PerVessel> vessels_;
  std::vector<ModeLogEntry> transitions_;
  std::uint64_t samples_ = 0;
  std::uint64_t transitions_missed_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace flotilla::gateway
