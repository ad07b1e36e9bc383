// The water (plant: RK4 step, actuator watchdog, sensor noise, realtime, the thrusters' limits
// and the physical state bounds beyond which a vessel is lost).
#include <cmath>
#include <cstdint>
#include <string>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr double kWholeMultipleTol = 1e-9;  // step_hz / control_rate_hz must be this close to an integer

// CyberShip II's thrusters when plant.actuators is left out (control-law.md section 6,
// plant/README.md): about twice the largest |tau| of the formed paper run (7.8 N surge, 9.5 N
// sway, 2.4 N m yaw).
const ActuatorLimits kDefaultActuators{true, Vector3(20.0, 20.0, 5.0), Vector3::Zero()};

// plant.actuators: the thrusters' limits (N, N, N m) and optional rate limits (per second).
ActuatorLimits read_actuators(const Field& field) {
  const Section section(field, {"enabled", "max_abs", "max_rate_per_s"});
  ActuatorLimits spec = kDefaultActuators;
  spec.enabled = section["enabled"].boolean();
  if (!spec.enabled) {
    section.restrict_to({"enabled"}, "with enabled false (unbounded actuators)");
    return spec;
  }
  spec.max_abs = section["max_abs"].numbers<3>(positive(1e6));
  if (section.has("max_rate_per_s")) spec.max_rate_per_s = section["max_rate_per_s"].numbers<3>(closed(0.0, 1e9));
  return spec;
}

StateBounds read_state_bounds(const Field& field) {
  const Section section(field, {"max_speed_mps", "max_yaw_rate_radps", "max_abs_position_m"});
  StateBounds spec;
  spec.max_speed_mps = optional_number(section, "max_speed_mps", positive(1e4), spec.max_speed_mps);
  spec.max_yaw_rate_radps = optional_number(section, "max_yaw_rate_radps", positive(1e4), spec.max_yaw_rate_radps);
  spec.max_abs_position_m = optional_number(section, "max_abs_position_m", positive(1e9), spec.max_abs_position_m);
  return spec;
}

SensorNoiseSpec read_sensor_noise(const Field& field) {
  const Section section(field, {"seed", "position_std_m", "heading_std_rad", "velocity_std_mps", "yaw_rate_std_radps"});
  SensorNoiseSpec spec;
  spec.seed = static_cast<std::uint32_t>(optional_number(section, "seed", closed(0.0, 4294967295.0), spec.seed));
  spec.position_std_m = optional_number(section, "position_std_m", closed(0.0, 10.0), 0.0);
  spec.heading_std_rad = optional_number(section, "heading_std_rad", closed(0.0, 1.0), 0.0);
  spec.velocity_std_mps = optional_number(section, "velocity_std_mps", closed(0.0, 10.0), 0.0);
  spec.yaw_rate_std_radps = optional_number(section, "yaw_rate_std_radps", closed(0.0, 10.0), 0.0);
  return spec;
}

}  // namespace

PlantSpec read_plant(const Field& field, double control_rate_hz) {
  const Section section(field, {"step_hz", "actuator_watchdog_ms", "sensor_noise", "realtime", "actuators", "state_bounds"});
  const Field step = section["step_hz"];
  PlantSpec spec;
  spec.step_hz = step.number(closed(100.0, 1e5));
  spec.actuator_watchdog_ms = optional_number(section, "actuator_watchdog_ms", closed(1.0, 60000.0), spec.actuator_watchdog_ms);
  if (section.has("sensor_noise")) spec.sensor_noise = read_sensor_noise(section["sensor_noise"]);
  if (section.has("realtime")) spec.realtime = read_realtime(section["realtime"], false);
  spec.actuators = section.has("actuators") ? read_actuators(section["actuators"]) : kDefaultActuators;
  if (section.has("state_bounds")) spec.state_bounds = read_state_bounds(section["state_bounds"]);
  const double ratio = spec.step_hz / control_rate_hz;
  if (ratio < 1.0 - kWholeMultipleTol || std::abs(ratio - std::round(ratio)) > kWholeMultipleTol) {
    fail(step.path(),
         format_number(spec.step_hz) + " is not a whole multiple of firmware.control_rate_hz " +
             format_number(control_rate_hz) + " (ratio " + format_rounded(ratio) + ")",
         "k * " + format_number(control_rate_hz) + " for a whole k >= 1, within [100, 100000]");
  }
  return spec;
}

}  // namespace flotilla::scenario_yaml
