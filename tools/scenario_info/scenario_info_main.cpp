// flotilla-scenario-info: validates a scenario and prints what a launcher needs to start its fleet.
//   flotilla-scenario-info SCENARIO [--set KEY=VALUE]...
// Prints one JSON object on stdout:
//   {"name": ..., "duration_s": ..., "control_rate_hz": ..., "vessel_ids": [1, ...],
//    "domain_id": ..., "transport": "shm|udp|both", "network": "loopback|namespaces", "vessels_per_host": n, "discovery": "simple|server", "security": bool, "keys_dir": str|null, "sample_period_s": ..., "startup_timeout_s": ...,
//    "realtime": {"fifo_priority", "comms_fifo_priority", "cpu", "lock_memory", "warmup_cycles"},
//    "timing_budget": {...}, "fault_kinds": [the kind of each entry of faults:, in order],
//    "process_faults": [{"kind", "vessel", "start_s", "end_s" (null: none)}, ...],
//    "network_faults": [{"kind", "start_s", "end_s", "links": [[from, to], ...] (participant ids),
//                        "probability", "delay_ms", "jitter_ms", "reorder_delay_ms"}, ...]}
// Exit codes: 0 the scenario is valid, 2 bad usage or a refused scenario (the message on stderr).
#include <cstdio>
#include <string>
#include <variant>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "common/results/json_text.hpp"

namespace {

constexpr const char* kUsage = "usage: flotilla-scenario-info SCENARIO [--set KEY=VALUE]...\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla-scenario-info: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path;
  std::vector<std::string> overrides;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (arg == "--set") {
      if (k + 1 >= argc) return usage_error("--set needs a value KEY=VALUE");
      overrides.emplace_back(argv[++k]);
    } else if (arg.rfind("--set=", 0) == 0) {
      overrides.push_back(arg.substr(6));
    } else if (!arg.empty() && arg[0] == '-') {
      return usage_error("unknown option " + arg);
    } else if (scenario_path.empty()) {
      scenario_path = arg;
    } else {
      return usage_error("unexpected argument " + arg);
    }
  }
  if (scenario_path.empty()) return usage_error("a SCENARIO file is required");

  const auto loaded = flotilla::load_scenario(scenario_path, overrides);
  if (const auto* error = std::get_if<flotilla::ConfigError>(&loaded)) {
    std::fprintf(stderr, "%s\n", error->message.c_str());
    return 2;
  }
  const flotilla::Scenario& scenario = std::get<flotilla::Scenario>(loaded);

  std::string ids;
  for (const flotilla::VesselSpec& vessel : scenario.vessels) {
    ids += (ids.empty() ? "" : ", ") + std::to_string(vessel.id);
  }
  using flotilla::json_number;
  using flotilla::json_string;
  std::string fault_kinds, process_faults, network_faults;
  for (const flotilla::FaultSpec& fault : scenario.faults) {
    fault_kinds += (fault_kinds.empty() ? "" : ", ") + json_string(flotilla::fault_kind_name(fault.kind));
    if (flotilla::fault_class(fault.kind) == flotilla::FaultClass::kNetwork) {
      std::string links;
      for (std::int32_t from = 0; from < flotilla::kFaultEndpointCount; ++from) {
        for (std::int32_t to = 0; to < flotilla::kFaultEndpointCount; ++to) {
          if (!fault.links.contains(from, to)) continue;
          links += (links.empty() ? "[" : ", [") + std::to_string(from) + ", " + std::to_string(to) + "]";
        }
      }
      network_faults += std::string(network_faults.empty() ? "" : ", ") + "{\"kind\": " +
                        json_string(flotilla::fault_kind_name(fault.kind)) + ", \"start_s\": " + json_number(fault.start_s) +
                        ", \"end_s\": " + json_number(fault.effective_end_s(scenario.duration_s)) +
                        ", \"links\": [" + links + "], \"probability\": " + json_number(fault.link.loss_probability) +
                        ", \"delay_ms\": " + json_number(fault.link.delay_ms) +
                        ", \"jitter_ms\": " + json_number(fault.link.jitter_ms) +
                        ", \"reorder_delay_ms\": " + json_number(fault.link.reorder_delay_ms) + "}";
    }
    if (flotilla::fault_class(fault.kind) != flotilla::FaultClass::kProcess) continue;
    process_faults += std::string(process_faults.empty() ? "" : ", ") + "{\"kind\": " +
                      json_string(flotilla::fault_kind_name(fault.kind)) + ", \"vessel\": " + std::to_string(fault.vessel) +
                      ", \"start_s\": " + json_number(fault.start_s) +
                      ", \"end_s\": " + (fault.end_s ? json_number(*fault.end_s) : std::string("null")) + "}";
  }
  const flotilla::RealtimeSpec& rt = scenario.firmware.realtime;
  const flotilla::TimingBudget& budget = scenario.firmware.timing_budget;
  std::printf(
      "{\"name\": %s, \"duration_s\": %s, \"control_rate_hz\": %s, \"vessel_ids\": [%s], "
      "\"domain_id\": %u, \"transport\": %s, \"network\": %s, \"vessels_per_host\": %d, \"discovery\": %s, \"security\": %s, \"keys_dir\": %s, "
      "\"sample_period_s\": %s, \"startup_timeout_s\": %s, "
      "\"realtime\": {\"fifo_priority\": %d, \"comms_fifo_priority\": %d, \"cpu\": %d, \"lock_memory\": %s, "
      "\"warmup_cycles\": %d}, "
      "\"timing_budget\": {\"wakeup_p99_vs_cyclictest\": %s, \"sensor_to_actuator_p99_periods\": %s, "
      "\"sensor_to_actuator_p50_vs_dds\": %s, \"max_overruns\": %d, \"max_allocations\": %d, "
      "\"max_page_faults\": %d}, \"fault_kinds\": [%s], \"process_faults\": [%s], \"network_faults\": [%s]}\n",
      json_string(scenario.name).c_str(), json_number(scenario.duration_s).c_str(),
      json_number(scenario.firmware.control_rate_hz).c_str(), ids.c_str(),
      static_cast<unsigned>(scenario.fleet.domain_id), json_string(scenario.fleet.transport).c_str(),
      json_string(scenario.fleet.network).c_str(), scenario.fleet.vessels_per_host, json_string(scenario.fleet.discovery).c_str(),
      scenario.fleet.security ? "true" : "false",
      scenario.fleet.keys_dir.empty() ? "null" : json_string(scenario.fleet.keys_dir).c_str(),
      json_number(scenario.sample_period_s).c_str(), json_number(scenario.fleet.startup_timeout_s).c_str(),
      rt.fifo_priority, rt.comms_fifo_priority, rt.cpu, rt.lock_memory ? "true" : "false", rt.warmup_cycles,
      json_number(budget.wakeup_p99_vs_cyclictest).c_str(), json_number(budget.sensor_to_actuator_p99_periods).c_str(),
      json_number(budget.sensor_to_actuator_p50_vs_dds).c_str(), budget.max_overruns, budget.max_allocations,
      budget.max_page_faults, fault_kinds.c_str(), process_faults.c_str(), network_faults.c_str());
  return std::fflush(stdout) == 0 ? 0 : 1;
}
