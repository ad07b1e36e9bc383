// The gateway's status, about once a second and at every change of the mission's state, in two
// forms: the human status line on stdout (unchanged format, gateway/README.md) and one JSON object
// per line for tools (--status-out, the launcher). Pure formatters (no Fast DDS, no logging, no
// clock): the caller fills a StatusReport.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace flotilla::gateway {

// starting: the gateway runs, its DDS side not up yet; waiting: the waiting mission is published
// and the gateway waits for the fleet; running: the mission runs and is recorded; stopped: the
// stop is published (outputs being written); done: the gateway is about to exit.
enum class MissionPhase : std::uint8_t { kStarting, kWaiting, kRunning, kStopped, kDone };
const char* mission_phase_name(MissionPhase phase);

struct StatusReport {
  double t_monotonic_s = 0.0;  // CLOCK_MONOTONIC when the report was made
  MissionPhase state = MissionPhase::kStarting;
  std::uint32_t epoch = 0;     // of the FormationCommand last published (0: none yet)
  double duration_s = 0.0;
  int vessel_count = 0;
  // The newest complete tick of the record (nullopt: none yet). Distance and error are NaN when a
  // position is (a diverged vessel): null in JSON, "nan" in the human line.
  std::optional<double> mission_time_s;
  std::optional<double> wall_left_s;  // the status line's estimate of the wall time left (the mission's pace so far)
  double min_distance_m = 0.0;
  double max_pos_error_m = 0.0;
  int vessels_lost = 0;        // vessels the plant recorded as lost
  int watchdog_tripped = 0;    // vessels whose thrust the plant's watchdog zeroed, at that tick
  int vessels_heard = 0;       // vessels that sent at least one Telemetry
  int vessels_up = 0;          // vessels whose newest Telemetry sees every other vessel
  bool plant_up = false;       // the plant sent truth of every vessel
  std::vector<int> modes;      // per vessel (index i: vessel i + 1): freshest mode code, -1 unknown
  std::uint64_t rejected_total = 0;  // the fleet's rejected samples
  // state done only: why the mission ended (end_reason_name, or what failed before it started),
  // the process's exit code.
  std::string end;
  std::optional<int> exit_code;
};

// One JSON object and '\n', keys in this order:
//   t_monotonic_s, state, epoch, mission_time_s, duration_s, vessels, vessels_heard, vessels_up,
//   plant_up, vessels_lost, watchdog_tripped, min_distance_m, max_pos_error_m, modes, rejected_total
// and, with state "done", end and exit_code. mission_time_s, min_distance_m and max_pos_error_m
// are null while no tick is complete (and null when not finite); modes is a list of mode names
// (waiting, nominal, degraded, failsafe), null for a vessel not heard yet.
std::string status_json_line(const StatusReport& report);

// The human line, without newline:
//   "[gateway] t  12.0/120.0 s | min dist 3.98 m | max pos err 0.012 m | modes N N N N | rejected 0"
// (" | LOST n" appended when vessels are lost), or with "t   -.-/120.0 s" and "-" values while no
// tick is complete.
std::string status_text_line(const StatusReport& report);

}  // namespace flotilla::gateway
