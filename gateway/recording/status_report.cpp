#include "gateway/recording/status_report.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include <cmath>

#include "gateway/recording/telemetry_log.hpp"

namespace flotilla::gateway {

namespace {

using nlohmann::ordered_json;

ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json modes_json(const std::vector<int>& modes) {
  ordered_json out = ordered_json::array();
  for (int m : modes) out.push_back(m < 0 ? ordered_json(nullptr) : ordered_json(mode_name(static_cast<std::uint8_t>(m))));
  return out;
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
  const bool tick = r.mission_time_s.has_value();
  ordered_json line = {{"t_monotonic_s", r.t_monotonic_s},
                       {"state", mission_phase_name(r.state)},
                       {"epoch", r.epoch},
                       {"mission_time_s", tick ? number(*r.mission_time_s) : ordered_json(nullptr)},
                       {"duration_s", number(r.duration_s)},
                       {"vessels", r.vessel_count},
                       {"vessels_heard", r.vessels_heard},
                       {"vessels_up", r.vessels_up},
                       {"plant_up", r.plant_up},
                       {"vessels_lost", r.vessels_lost},
                       {"watchdog_tripped", r.watchdog_tripped},
                       {"min_distance_m", tick ? number(r.min_distance_m) : ordered_json(nullptr)},
                       {"max_pos_error_m", tick ? number(r.max_pos_error_m) : ordered_json(nullptr)},
                       {"modes", modes_json(r.modes)},
                       {"rejected_total", r.rejected_total}};
  if (r.state == MissionPhase::kDone) {
    line["end"] = r.end;
    line["exit_code"] = r.exit_code ? ordered_json(*r.exit_code) : ordered_json(nullptr);
  }
  return line.dump() + "\n";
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
