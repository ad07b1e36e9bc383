// Loading a scenario file (YAML) into a validated Scenario (scenario.hpp). Every key carries its
// unit and has a valid range; all of it is checked here, once, and a bad file is refused with one
// line naming the file, the dotted key and what is allowed. The format is in README.md.
// yaml-cpp stays behind this boundary: none of its types or exceptions leave the loader.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/config/scenario.hpp"

namespace flotilla {

// Why a scenario was refused, one line:
//   "<file>: <dotted.key>: <what is wrong>; allowed: <range or values>"
// (a YAML syntax error: "<file>:<line>:<column>: YAML syntax error: <what>").
struct ConfigError {
  std::string message;
};

// Loads and validates the scenario in `path`. Each override is "dotted.key=yaml_value", e.g.
// "firmware.control_rate_hz=50", "controller.k1_per_s=[5,5,5]" or "vessels[1].offset_m=[1,-2]"
// (list indices count from 0), applied in order onto the parsed YAML before validation; a key
// that the file lacks is added. A malformed override, or one whose key the format does not know,
// is a ConfigError that quotes the override. Never throws.
std::variant<Scenario, ConfigError> load_scenario(const std::string& path,
                                                  const std::vector<std::string>& overrides = {});

// The metrics of metrics.json that a scenario's `checks` may bound. A list metric holds one value
// per vessel 2..N; the others are one number.
struct KnownMetric {
  std::string_view name;
  bool is_list;
};

inline constexpr std::array<KnownMetric, 19> kKnownMetrics{{
    {"min_pairwise_distance_m", false},
    {"max_pos_error_after_10s_m", false},
    {"max_pos_error_after_30s_m", false},
    {"max_pos_error_after_60s_m", false},
    {"max_heading_error_after_10s_rad", false},
    {"final_pos_error_m", false},
    {"max_formation_error_after_10s_m", false},
    {"final_distances_from_vessel1_m", true},
    {"lyapunov_initial", false},
    {"lyapunov_max_increase", false},
    {"lyapunov_max_increase_relative", false},
    {"sim_time_s", false},
    {"wall_time_s", false},
    {"realtime_factor", false},
    {"integrator_steps", false},
    {"rhs_evaluations", false},
    {"control_ticks", false},
    {"plant_steps", false},
    {"controller_fault_evaluations", false},
}};

}  // namespace flotilla
