// flotilla-reproduce: the offline reproduction behind `tools/flotilla reproduce`.
//   flotilla-reproduce SCENARIO --mode continuous|sampled --out DIR [--rate-hz F] [--integrator switching|dopri5|rosenbrock4] [--set KEY=VALUE]...
// Writes DIR/trajectory.csv, DIR/lyapunov.csv and DIR/metrics.json. Exit codes: 0 the run met
// the scenario's checks, 1 it did not, 2 bad usage or config.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace {

constexpr const char* kUsage =
    "usage: flotilla-reproduce SCENARIO --mode continuous|sampled --out DIR [--rate-hz F]\n"
    "       [--integrator switching|dopri5|rosenbrock4] [--set KEY=VALUE]...\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla reproduce: %s\n%s", message.c_str(), kUsage);
  return 2;
}

// How the run's log line names an integrator; nullptr for an unknown --integrator value.
const char* integrator_name(const std::string& value, flotilla::ContinuousIntegrator& integrator) {
  if (value == "switching") {
    integrator = flotilla::ContinuousIntegrator::kSwitching;
    return "Dormand-Prince 5(4) where not stiff, exponential Runge-Kutta 4 where stiff";
  }
  if (value == "dopri5") {
    integrator = flotilla::ContinuousIntegrator::kDopri5;
    return "adaptive Dormand-Prince 5(4)";
  }
  if (value == "rosenbrock4") {
    integrator = flotilla::ContinuousIntegrator::kRosenbrock4;
    return "Rosenbrock 4(3)";
  }
  return nullptr;
}

struct Arguments {
  std::string scenario_path;
  std::string mode;
  std::string out_dir;
  std::vector<std::string> overrides;
  flotilla::ContinuousOptions continuous;
  std::string integrator = "switching";
};

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    auto value = [&](const char* name) -> const char* {
      if (k + 1 >= argc) return nullptr;
      (void)name;
      return argv[++k];
    };
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", kUsage);
      return 0;
    } else if (arg == "--mode" || arg == "--out" || arg == "--rate-hz" || arg == "--set" || arg == "--integrator") {
      const char* v = value(arg.c_str());
      if (v == nullptr) return usage_error(arg + " needs a value");
      if (arg == "--mode") args.mode = v;
      if (arg == "--out") args.out_dir = v;
      if (arg == "--set") args.overrides.emplace_back(v);
      if (arg == "--integrator") args.integrator = v;
      if (arg == "--rate-hz") {
        char* end = nullptr;
        const double rate = std::strtod(v, &end);
        if (end == v || *end != '\0' || !(rate > 0.0)) return usage_error("--rate-hz must be a number > 0 (got '" + std::string(v) + "')");
        args.overrides.push_back(std::string("firmware.control_rate_hz=") + v);
      }
    } else if (!arg.empty() && arg[0] == '-') {
      return usage_error("unknown option " + arg);
    } else if (args.scenario_path.empty()) {
      args.scenario_path = arg;
    } else {
      return usage_error("unexpected argument " + arg);
    }
  }
  if (args.scenario_path.empty()) return usage_error("a SCENARIO file is required");
  if (args.mode != "continuous" && args.mode != "sampled") {
    return usage_error("--mode must be continuous or sampled (got '" + args.mode + "')");
  }
  if (args.out_dir.empty()) return usage_error("--out DIR is required");
  const char* integrator = integrator_name(args.integrator, args.continuous.integrator);
  if (integrator == nullptr) {
    return usage_error("--integrator must be switching, dopri5 or rosenbrock4 (got '" + args.integrator + "')");
  }

  auto loaded = flotilla::load_scenario(args.scenario_path, args.overrides);
  if (const auto* error = std::get_if<flotilla::ConfigError>(&loaded)) {
    std::fprintf(stderr, "flotilla reproduce: %s\n", error->message.c_str());
    return 2;
  }
  const flotilla::Scenario& scenario = std::get<flotilla::Scenario>(loaded);

  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec) return usage_error("cannot create --out " + args.out_dir + ": " + ec.message());

  flotilla::RunRecorder recorder(scenario.formation);
  const bool continuous = args.mode == "continuous";
  std::fprintf(stderr, "[reproduce] %s: %zu vessels, %s mode, %.1f s%s\n", scenario.name.c_str(),
               scenario.vessels.size(), args.mode.c_str(), scenario.duration_s,
               continuous ? (std::string(", ") + integrator).c_str()
                          : (", control " + std::to_string(scenario.firmware.control_rate_hz) + " Hz").c_str());
  const auto progress = [&](double t_s) {
    std::fprintf(stderr, "[reproduce] t = %6.1f / %.1f s\n", t_s, scenario.duration_s);
  };

  const auto wall_start = std::chrono::steady_clock::now();
  const flotilla::OfflineRunStats stats =
      continuous ? flotilla::run_continuous(scenario, args.continuous, recorder, progress)
                 : flotilla::run_sampled(scenario, recorder, progress);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::vector<flotilla::Metric> metrics = recorder.metrics();
  metrics.push_back({"wall_time_s", {wall_s}, false, {}, 0.0});
  metrics.push_back({"realtime_factor", {scenario.duration_s / wall_s}, false, {}, 0.0});
  metrics.push_back({continuous ? "integrator_steps" : "control_ticks", {static_cast<double>(stats.steps)}, false, {}, 0.0});
  metrics.push_back({continuous ? "rhs_evaluations" : "plant_steps", {static_cast<double>(stats.rhs_calls)}, false, {}, 0.0});
  if (continuous) {
    metrics.push_back({"jacobian_evaluations", {static_cast<double>(stats.jacobian_calls)}, false, {}, 0.0});
    metrics.push_back({"exponential_steps", {static_cast<double>(stats.switching.exponential_steps)}, false, {}, 0.0});
    metrics.push_back({"exponential_rejected_steps", {static_cast<double>(stats.switching.exponential_rejected)}, false, {}, 0.0});
    metrics.push_back({"linear_part_updates", {static_cast<double>(stats.switching.block_updates)}, false, {}, 0.0});
    metrics.push_back({"integrator_switches", {static_cast<double>(stats.switching.switches)}, false, {}, 0.0});
  }
  metrics.push_back({"controller_fault_evaluations", {static_cast<double>(stats.controller_fault_ticks)}, false, {}, 0.0});
  if (!continuous) {
    metrics.push_back({"saturated_steps", {static_cast<double>(stats.saturated_steps)}, false, {}, 0.0});
    metrics.push_back({"theta_hat_max_norm", {stats.theta_hat_max_norm}, false, {}, 0.0});
  }
  const auto& checks = continuous ? scenario.continuous_checks : scenario.sampled_checks;
  const std::vector<flotilla::CheckResult> results = flotilla::evaluate_checks(metrics, checks, scenario.duration_s);

  // The continuous reproduction is the paper's: every commanded tau delivered (plant.actuators and
  // the firmware's saturation, anti-windup and re-entry are the sampled run's and the fleet's).
  const flotilla::ActuatorLimits& limits = scenario.plant.actuators;
  char actuators[160];
  std::snprintf(actuators, sizeof(actuators), "limits %g N, %g N, %g N m", limits.max_abs(0), limits.max_abs(1),
                limits.max_abs(2));
  std::vector<std::pair<std::string, std::string>> info = {
      {"mode", args.mode}, {"scenario_file", scenario.source_path},
      {"actuators", continuous || !limits.enabled ? "unbounded (the paper's)" : actuators}};
  if (!continuous) {
    info.emplace_back("control_rate_hz", std::to_string(scenario.firmware.control_rate_hz));
    info.emplace_back("plant_step_hz", std::to_string(scenario.plant.step_hz));
  }
  std::string overrides;
  for (const auto& o : args.overrides) overrides += (overrides.empty() ? "" : "; ") + o;
  if (!overrides.empty()) info.emplace_back("overrides", overrides);

  std::string error;
  const std::string dir = args.out_dir + "/";
  if (!recorder.write_trajectory_csv(dir + "trajectory.csv", error) ||
      !recorder.write_lyapunov_csv(dir + "lyapunov.csv", error) ||
      !flotilla::write_metrics_json(dir + "metrics.json", scenario.name, info, metrics, results, error)) {
    std::fprintf(stderr, "flotilla reproduce: %s\n", error.c_str());
    return 1;
  }
  bool pass = true;
  for (const auto& r : results) pass = pass && r.pass;
  std::fprintf(stderr, "[reproduce] done in %.2f s wall (%.0fx real time); checks %s\n", wall_s,
               scenario.duration_s / wall_s, pass ? "passed" : "FAILED");
  return pass ? 0 : 1;
}
