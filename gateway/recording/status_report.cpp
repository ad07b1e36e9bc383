#include "gateway/recording/status_report.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "common/results/json_text.hpp"
#include "gateway/recording/telemetry_log.hpp"

namespace flotilla::gateway {

namespace {

std::string json_optional(const std::optional<double>& value) { return value ? json_number(*value) : "null"; }

std::string modes_json(const std::vector<int>& modes) {
  std::string out = "[";
  for (std::size_t k = 0; k < modes.size(); ++k) {
    if (k > 0) out += ", ";
    out += modes[k] < 0 ? "null" : json_string(mode_name(static_cast<std::uint8_t>(modes[k])));
  }
  return out + "]";
}

std::string modes_letters(const std::vector<int>& modes) {
  std::string out;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    if (k > 0) out += ' ';
    out += modes[k] < 0 ? '-' : mode_letter(static_cast<std::uint8_t>(modes[k]));
  }
  return out;
}

}  // namespace

const char* mission_phase_name(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::kStarting:
      return "starting";
    case MissionPhase::kWaiting:
      return "waiting";
    case MissionPhase::kRunning:
      return "running";
    case MissionPhase::kStopped:
      return "stopped";
    case MissionPhase::kDone:
      return "done";
  }
  return "?";
}

std::string status_json_line(const StatusReport& r) {
  char monotonic[48];
  std::snprintf(monotonic, sizeof(monotonic), "%.6f", r.t_monotonic_s);  // microseconds, at any uptime
  const bool tick = r.mission_time_s.has_value();
  std::string out = std::string("{\"t_monotonic_s\": ") + monotonic;
  out += ", \"state\": " + json_string(mission_phase_name(r.state));
  out += ", \"epoch\": " + std::to_string(r.epoch);
  out += ", \"mission_time_s\": " + json_optional(r.mission_time_s);
  out += ", \"duration_s\": " + json_number(r.duration_s);
  out += ", \"vessels\": " + std::to_string(r.vessel_count);
  out += ", \"vessels_heard\": " + std::to_string(r.vessels_heard);
  out += ", \"vessels_up\": " + std::to_string(r.vessels_up);
  out += std::string(", \"plant_up\": ") + (r.plant_up ? "true" : "false");
  out += ", \"vessels_lost\": " + std::to_string(r.vessels_lost);
  out += ", \"watchdog_tripped\": " + std::to_string(r.watchdog_tripped);
  out += ", \"min_distance_m\": " + (tick ? json_number(r.min_distance_m) : std::string("null"));
  out += ", \"max_pos_error_m\": " + (tick ? json_number(r.max_pos_error_m) : std::string("null"));
  out += ", \"modes\": " + modes_json(r.modes);
  out += ", \"rejected_total\": " + std::to_string(r.rejected_total);
  if (r.state == MissionPhase::kDone) {
    out += ", \"end\": " + json_string(r.end);
    out += ", \"exit_code\": " + (r.exit_code ? std::to_string(*r.exit_code) : std::string("null"));
  }
  return out + "}\n";
}

std::string status_text_line(const StatusReport& r) {
  const std::string modes = modes_letters(r.modes);
  const auto rejected = static_cast<unsigned long long>(r.rejected_total);
  char line[256];
  if (r.mission_time_s) {
    char left[32] = "";
    if (r.wall_left_s) std::snprintf(left, sizeof(left), ", %.0f s left", std::max(0.0, *r.wall_left_s));
    std::snprintf(line, sizeof(line),
                  "[gateway] t %5.1f/%.1f s%s | min dist %.2f m | max pos err %.3f m | modes %s | rejected %llu",
                  *r.mission_time_s, r.duration_s, left, r.min_distance_m, r.max_pos_error_m, modes.c_str(), rejected);
    if (r.vessels_lost > 0) {
      const std::size_t used = std::strlen(line);
      std::snprintf(line + used, sizeof(line) - used, " | LOST %d", r.vessels_lost);
    }
  } else {
    std::snprintf(line, sizeof(line),
                  "[gateway] t   -.-/%.1f s | min dist - m | max pos err - m | modes %s | rejected %llu",
                  r.duration_s, modes.c_str(), rejected);
  }
  return line;
}

}  // namespace flotilla::gateway
