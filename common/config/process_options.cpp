#include "common/config/process_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/config/scenario_loader.hpp"

namespace flotilla {

std::optional<ProcessOptions> parse_process_options(int argc, char** argv, const std::string& program,
                                                    const std::vector<std::string>& extra_options,
                                                    const std::vector<std::string>& required) {
  auto refuse = [&](const std::string& message) -> std::optional<ProcessOptions> {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), message.c_str());
    return std::nullopt;
  };
  std::string scenario_path, clock = "realtime", domain, transport, security_dir;
  std::vector<std::string> overrides;
  std::map<std::string, std::string> extra;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      std::string usage = "usage: " + program + " --scenario FILE [--set KEY=VALUE]... [--clock realtime|lockstep] "
                          "[--domain D] [--transport shm|udp|both] [--security-dir DIR]";
      for (const auto& o : extra_options) usage += " " + o + " VALUE";
      std::printf("%s\n", usage.c_str());
      std::exit(0);
    }
    const bool known = arg == "--scenario" || arg == "--set" || arg == "--clock" || arg == "--domain" ||
                       arg == "--transport" || arg == "--security-dir" ||
                       std::find(extra_options.begin(), extra_options.end(), arg) != extra_options.end();
    if (!known) return refuse("unknown argument '" + arg + "' (see --help)");
    if (k + 1 >= argc) return refuse(arg + " needs a value");
    const std::string value = argv[++k];
    if (arg == "--scenario") scenario_path = value;
    else if (arg == "--set") overrides.push_back(value);
    else if (arg == "--clock") clock = value;
    else if (arg == "--domain") domain = value;
    else if (arg == "--transport") transport = value;
    else if (arg == "--security-dir") security_dir = value;
    else extra[arg] = value;
  }
  if (scenario_path.empty()) return refuse("--scenario FILE is required");
  for (const auto& name : required) {
    if (extra.find(name) == extra.end()) return refuse(name + " is required");
  }
  ProcessOptions options;
  if (clock == "realtime") options.clock = ClockMode::kRealtime;
  else if (clock == "lockstep") options.clock = ClockMode::kLockstep;
  else return refuse("--clock must be realtime or lockstep (got '" + clock + "')");
  if (!domain.empty()) overrides.push_back("fleet.domain_id=" + domain);
  if (!transport.empty()) overrides.push_back("fleet.transport=" + transport);
  if (!security_dir.empty()) overrides.push_back("fleet.keys_dir=" + security_dir);
  auto loaded = load_scenario(scenario_path, overrides);
  if (const auto* error = std::get_if<ConfigError>(&loaded)) return refuse(error->message);
  options.scenario = std::get<Scenario>(std::move(loaded));
  const std::string keys = security_key_folder_problem(options.scenario.fleet);
  if (!keys.empty()) return refuse(keys);
  options.extra = std::move(extra);
  return options;
}

std::string security_key_folder_problem(const FleetSpec& fleet) {
  if (!fleet.security || !fleet.keys_dir.empty()) return "";
  return "fleet.security is on and no key folder is given: pass --security-dir DIR (tools/flotilla makes the "
         "fleet's keys, tools/security/make_fleet_pki.py makes them by hand), set fleet.keys_dir, or set fleet.security=off";
}

double control_period_s(const Scenario& scenario) {
  const long long substeps = std::llround(scenario.plant.step_hz / scenario.firmware.control_rate_hz);
  return static_cast<double>(substeps) / scenario.plant.step_hz;
}

}  // namespace flotilla
