// The control law (controller: gains, potential, robust term, input limits) and the vessel
// computers' firmware (firmware: rate, bounded virtual control, adaptation, re-entry, realtime,
// timing_budget, checkpoint age).
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr Range kGain = positive(1e4);  // every controller gain
constexpr double kMaxExponent = 700.0;  // e^700 is still a finite double

// Defaults of the firmware's optional sections (control-law.md section 6): the adaptation
// projected onto a ball of twice the largest |Theta_hat| of the formed paper run and frozen while
// saturated, a re-entry ramp at 0.5 m/s.
const AdaptationSpec kFirmwareAdaptation{120.0, true};
const ReentrySpec kFirmwareReentry{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};

// The smallest |p_i - p_j| over the pairs of vessels (+inf for one vessel), and that pair.
struct ClosestPair {
  double distance_m = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  std::size_t j = 0;
};

template <typename PointOf>
ClosestPair closest_pair(const std::vector<VesselSpec>& vessels, PointOf point_of) {
  ClosestPair best;
  for (std::size_t j = 1; j < vessels.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double d = (point_of(vessels[j]) - point_of(vessels[i])).norm();
      if (d < best.distance_m) best = {d, i, j};
    }
  }
  return best;
}

std::string vessel_pair(const ClosestPair& pair) {
  return "vessels[" + std::to_string(pair.i) + "] and vessels[" + std::to_string(pair.j) + "]";
}

PotentialSpec read_potential(const Field& field, const std::vector<VesselSpec>& vessels) {
  const Section section(field, {"kind", "include_heading", "sensing_radius_m"});
  PotentialSpec spec;
  spec.kind = section["kind"].choice<PotentialKind>(
      {{"global", PotentialKind::kGlobal}, {"local", PotentialKind::kLocal}});
  if (spec.kind == PotentialKind::kGlobal) {
    section.restrict_to({"kind", "include_heading"}, "with kind global");
  }
  spec.include_heading = section["include_heading"].boolean();
  if (spec.kind == PotentialKind::kLocal) {
    const Field radius = section["sensing_radius_m"];
    spec.sensing_radius_m = radius.number(positive(1e4));
    // The local potential is flat beyond R: every desired distance |l_i - l_j| must be >= R.
    const ClosestPair pair = closest_pair(vessels, [](const VesselSpec& v) { return v.offset_m; });
    if (spec.sensing_radius_m > pair.distance_m) {
      fail(radius.path(),
           format_number(spec.sensing_radius_m) + " is greater than the smallest offset distance " +
               format_rounded(pair.distance_m) + " m (" + vessel_pair(pair) + ")",
           "(0, " + format_rounded(pair.distance_m) + "]");
    }
  }
  return spec;
}

RobustTermSpec read_robust_term(const Field& field, double duration_s) {
  const Section section(field,
                        {"enabled", "epsilon_w", "alpha_per_s", "gain_cap_enabled", "gain_cap", "chi_n"});
  RobustTermSpec spec;
  spec.enabled = section["enabled"].boolean();
  spec.epsilon_w = section["epsilon_w"].number(positive(1e6));
  const Field alpha = section["alpha_per_s"];
  spec.alpha_per_s = alpha.number(positive(100.0));
  spec.cap_enabled = section["gain_cap_enabled"].boolean();
  spec.gain_cap = section["gain_cap"].number(closed(1.0, 1e12));
  spec.chi_n = section["chi_n"].numbers<3>(closed(0.0, 1e6));
  if (!spec.cap_enabled && spec.alpha_per_s * duration_s > kMaxExponent) {
    fail(alpha.path(),
         "e^(alpha_per_s duration_s) overflows without the gain cap (alpha_per_s duration_s = " +
             format_rounded(spec.alpha_per_s * duration_s) + ")",
         "alpha_per_s <= " + format_rounded(kMaxExponent / duration_s) + " with gain_cap_enabled false");
  }
  return spec;
}

InputLimits read_input_limits(const Field& field, const std::vector<VesselSpec>& vessels) {
  const Section section(field,
                        {"max_speed_mps", "max_yaw_rate_radps", "max_abs_position_m", "min_separation_m"});
  InputLimits limits;
  limits.max_speed_mps = section["max_speed_mps"].number(positive(1e4));
  limits.max_yaw_rate_radps = section["max_yaw_rate_radps"].number(positive(1e4));
  limits.max_abs_position_m = section["max_abs_position_m"].number(positive(1e9));
  const Field separation = section["min_separation_m"];
  limits.min_separation_m = separation.number(positive(1.0));
  // Below min_separation_m the controller sees contact: neither the formation nor the start may be.
  const ClosestPair offsets = closest_pair(vessels, [](const VesselSpec& v) { return v.offset_m; });
  const ClosestPair starts =
      closest_pair(vessels, [](const VesselSpec& v) { return Vector2(v.initial_pose.head<2>()); });
  for (const auto& [pair, what] : {std::pair{offsets, "offsets"}, std::pair{starts, "initial positions"}}) {
    if (limits.min_separation_m >= pair.distance_m) {
      fail(separation.path(),
           format_number(limits.min_separation_m) + " m is not below the distance " +
               format_rounded(pair.distance_m) + " m of the " + what + " of " + vessel_pair(pair),
           "(0, " + format_rounded(pair.distance_m) + ")");
    }
  }
  return limits;
}

TimingBudget read_timing_budget(const Field& field) {
  const Section section(field, {"wakeup_p99_vs_cyclictest", "sensor_to_actuator_p99_periods",
                                "sensor_to_actuator_p50_vs_dds", "max_overruns", "max_allocations", "max_page_faults"});
  TimingBudget spec;
  spec.wakeup_p99_vs_cyclictest = optional_number(section, "wakeup_p99_vs_cyclictest", positive(1000.0), spec.wakeup_p99_vs_cyclictest);
  spec.sensor_to_actuator_p99_periods =
      optional_number(section, "sensor_to_actuator_p99_periods", positive(1000.0), spec.sensor_to_actuator_p99_periods);
  spec.sensor_to_actuator_p50_vs_dds =
      optional_number(section, "sensor_to_actuator_p50_vs_dds", positive(1000.0), spec.sensor_to_actuator_p50_vs_dds);
  auto count = [&](const std::string& key, int fallback) {
    if (!section.has(key)) return fallback;
    const double value = section[key].number(closed(0.0, 1e9));
    if (value != std::floor(value)) fail(section.child_path(key), format_number(value) + " is not a whole number",
                                         "a whole number in " + closed(0.0, 1e9).text());
    return static_cast<int>(value);
  };
  spec.max_overruns = count("max_overruns", spec.max_overruns);
  spec.max_allocations = count("max_allocations", spec.max_allocations);
  spec.max_page_faults = count("max_page_faults", spec.max_page_faults);
  return spec;
}

// The firmware's anti-windup (firmware.adaptation); every key optional.
AdaptationSpec read_adaptation(const Field& field) {
  const Section section(field, {"theta_hat_max_norm", "freeze_when_saturated"});
  AdaptationSpec spec = kFirmwareAdaptation;
  spec.theta_hat_max_norm = optional_number(section, "theta_hat_max_norm", closed(0.0, 1e6), spec.theta_hat_max_norm);
  if (section.has("freeze_when_saturated")) spec.freeze_when_saturated = section["freeze_when_saturated"].boolean();
  return spec;
}

// The firmware's re-entry ramp (firmware.reentry); every key optional.
ReentrySpec read_reentry(const Field& field) {
  const Section section(field, {"enabled", "max_speed_mps", "max_accel_mps2", "max_yaw_rate_radps", "max_yaw_accel_radps2",
                                "min_duration_s", "max_duration_s"});
  ReentrySpec spec = kFirmwareReentry;
  if (section.has("enabled")) spec.enabled = section["enabled"].boolean();
  spec.max_speed_mps = optional_number(section, "max_speed_mps", positive(100.0), spec.max_speed_mps);
  spec.max_accel_mps2 = optional_number(section, "max_accel_mps2", positive(100.0), spec.max_accel_mps2);
  spec.max_yaw_rate_radps = optional_number(section, "max_yaw_rate_radps", positive(100.0), spec.max_yaw_rate_radps);
  spec.max_yaw_accel_radps2 = optional_number(section, "max_yaw_accel_radps2", positive(100.0), spec.max_yaw_accel_radps2);
  spec.min_duration_s = optional_number(section, "min_duration_s", closed(0.0, 600.0), spec.min_duration_s);
  spec.max_duration_s = optional_number(section, "max_duration_s", closed(0.0, 600.0), spec.max_duration_s);
  if (spec.max_duration_s < spec.min_duration_s)
    fail(section.child_path("max_duration_s"),
         format_number(spec.max_duration_s) + " s is shorter than min_duration_s " + format_number(spec.min_duration_s),
         "[min_duration_s, 600]");
  return spec;
}

}  // namespace

ControllerSection read_controller(const Field& field, const std::vector<VesselSpec>& vessels,
                                  double duration_s) {
  const Section section(field, {"k1_per_s", "w_n_s_per_m", "k_sigma_n", "gamma", "delta_per_s", "sigma_form",
                                "potential", "robust_term", "theta_hat_initial", "input_limits"});
  ControllerSection out;
  ControllerConfig& config = out.config;
  config.gains.k1_per_s = section["k1_per_s"].numbers<3>(kGain);
  config.gains.w_n_s_per_m = section["w_n_s_per_m"].numbers<3>(kGain);
  config.gains.k_sigma_n = section["k_sigma_n"].numbers<3>(kGain);
  config.gains.gamma = section["gamma"].number_or_numbers<kParameterCount>(kGain);
  config.gains.delta_per_s = section["delta_per_s"].number(kGain);
  config.sigma_form = section["sigma_form"].choice<SigmaForm>(
      {{"body", SigmaForm::kBody}, {"faithful", SigmaForm::kFaithful}});
  config.potential = read_potential(section["potential"], vessels);
  config.robust = read_robust_term(section["robust_term"], duration_s);
  out.theta_hat_start = section["theta_hat_initial"].choice<ThetaHatStart>(
      {{"zero", ThetaHatStart::kZero}, {"model", ThetaHatStart::kModel}});
  config.limits = read_input_limits(section["input_limits"], vessels);
  config.virtual_control = VirtualControl::kUnbounded;  // the paper's continuous-time law
  return out;
}

// firmware.realtime or plant.realtime (the plant has no warm-up: it records from the first tick).
RealtimeSpec read_realtime(const Field& field, bool vessel) {
  std::vector<std::string> keys = {"lock_memory", "lock_all_pages", "fifo_priority", "comms_fifo_priority", "cpu", "comms_cpu",
                                   "prefault_stack_kib"};
  if (vessel) keys.push_back("warmup_cycles");
  const Section section(field, keys);
  RealtimeSpec spec;
  if (section.has("lock_memory")) spec.lock_memory = section["lock_memory"].boolean();
  if (section.has("lock_all_pages")) spec.lock_all_pages = section["lock_all_pages"].boolean();
  auto whole = [&](const std::string& key, double lo, double hi, int fallback) {
    if (!section.has(key)) return fallback;
    const double value = section[key].number(closed(lo, hi));
    if (value != std::floor(value)) fail(section.child_path(key), format_number(value) + " is not a whole number",
                                         "a whole number in " + closed(lo, hi).text());
    return static_cast<int>(value);
  };
  spec.fifo_priority = whole("fifo_priority", 0, 99, spec.fifo_priority);
  spec.comms_fifo_priority = whole("comms_fifo_priority", 0, 99, spec.comms_fifo_priority);
  spec.cpu = whole("cpu", -1, 1023, spec.cpu);
  spec.comms_cpu = whole("comms_cpu", -1, 1023, spec.comms_cpu);
  spec.warmup_cycles = whole("warmup_cycles", 0, 1e6, spec.warmup_cycles);
  spec.prefault_stack_kib = optional_number(section, "prefault_stack_kib", closed(0.0, 65536.0), spec.prefault_stack_kib);
  return spec;
}

FirmwareSpec read_firmware(const Field& field, const ControllerConfig& controller) {
  const Section section(field, {"control_rate_hz", "virtual_control", "virtual_speed_limit", "realtime", "timing_budget",
                                "adaptation", "reentry", "checkpoint_max_age_s", "record_ticks", "durable_writes"});
  FirmwareSpec spec;
  if (section.has("realtime")) spec.realtime = read_realtime(section["realtime"], true);
  if (section.has("timing_budget")) spec.timing_budget = read_timing_budget(section["timing_budget"]);
  spec.control_rate_hz = section["control_rate_hz"].number(closed(1.0, 2000.0));
  spec.controller = controller;
  spec.controller.virtual_control = section["virtual_control"].choice<VirtualControl>(
      {{"bounded", VirtualControl::kBounded}, {"unbounded", VirtualControl::kUnbounded}});
  const Section limit(section["virtual_speed_limit"], {"x_mps", "y_mps", "heading_radps"});
  const double x_mps = limit["x_mps"].number(positive(100.0));
  const double y_mps = limit["y_mps"].number(positive(100.0));
  const double heading_radps = limit["heading_radps"].number(positive(100.0));
  spec.controller.virtual_speed_limit = Vector3(x_mps, y_mps, heading_radps);
  spec.controller.adaptation = section.has("adaptation") ? read_adaptation(section["adaptation"]) : kFirmwareAdaptation;
  spec.controller.reentry = section.has("reentry") ? read_reentry(section["reentry"]) : kFirmwareReentry;
  spec.checkpoint_max_age_s = optional_number(section, "checkpoint_max_age_s", closed(0.0, 86400.0), spec.checkpoint_max_age_s);
  if (section.has("record_ticks")) spec.record_ticks = section["record_ticks"].boolean();
  if (section.has("durable_writes")) {
    spec.durable_writes = section["durable_writes"].choice<std::string>(
        {{"writer_thread", "writer_thread"}, {"transmit_thread", "transmit_thread"}});
  }
  return spec;
}

}  // namespace flotilla::scenario_yaml
