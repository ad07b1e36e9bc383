// The command line shared by the fleet's processes (plant, vessel, gateway):
//   --scenario FILE [--set KEY=VALUE]... [--clock realtime|lockstep] [--domain D]
//   [--transport shm|udp|both] [--security-dir DIR] plus the process's own options (e.g. --vessel-id).
// The scenario is loaded and validated here; --domain, --transport and --security-dir (the
// fleet's DDS Security keys: fleet.keys_dir) override its fleet section.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"

namespace flotilla {

enum class ClockMode { kRealtime, kLockstep };

struct ProcessOptions {
  Scenario scenario;
  ClockMode clock = ClockMode::kRealtime;
  std::map<std::string, std::string> extra;  // the process's own options, by name (e.g. "--vessel-id")
};

// Parses and validates; on a bad command line or config, prints one line naming the problem
// (prefixed with `program`) and returns std::nullopt: the caller exits with code 2.
// `extra_options` lists the process's own options that take a value; `required` those it needs.
std::optional<ProcessOptions> parse_process_options(int argc, char** argv, const std::string& program,
                                                    const std::vector<std::string>& extra_options,
                                                    const std::vector<std::string>& required);

// Why a process cannot join the fleet's DDS domain as configured: security on and no key folder
// ("" when it can).
std::string security_key_folder_problem(const FleetSpec& fleet);

// The control period exactly as the plant and the offline reproduction compute it.
double control_period_s(const Scenario& scenario);

}  // namespace flotilla
