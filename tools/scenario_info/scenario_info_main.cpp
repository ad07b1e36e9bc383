// flotilla-scenario-info: validates a scenario and prints what a launcher needs to start its fleet.
//   flotilla-scenario-info SCENARIO [--set KEY=VALUE]...
// Prints one JSON object on stdout (nlohmann):
//   {"name": ..., "duration_s": ..., "control_rate_hz": ..., "vessel_ids": [1, ...],
//    "domain_id": ..., "transport": "shm|udp|both", "network": "loopback|namespaces", "vessels_per_host": n, "discovery": "simple|server", "security": bool, "keys_dir": str|null, "sample_period_s": ..., "startup_timeout_s": ..., "view_port": n, "nmea_udp_port": n,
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

#include <nlohmann/json.hpp>

#include <cmath>

#include "common/config/scenario_loader.hpp"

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

  using nlohmann::ordered_json;
  const auto number = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json ids = ordered_json::array(), kinds = ordered_json::array();
  ordered_json process_faults = ordered_json::array(), network_faults = ordered_json::array();
  for (const flotilla::VesselSpec& vessel : scenario.vessels) ids.push_back(vessel.id);
  for (const flotilla::FaultSpec& fault : scenario.faults) {
    kinds.push_back(flotilla::fault_kind_name(fault.kind));
    if (flotilla::fault_class(fault.kind) == flotilla::FaultClass::kNetwork) {
      ordered_json links = ordered_json::array();
      for (std::int32_t from = 0; from < flotilla::kFaultEndpointCount; ++from) {
        for (std::int32_t to = 0; to < flotilla::kFaultEndpointCount; ++to) {
          if (fault.links.contains(from, to)) links.push_back({from, to});
        }
      }
      network_faults.push_back({{"kind", flotilla::fault_kind_name(fault.kind)}, {"start_s", number(fault.start_s)},
                                {"end_s", number(fault.effective_end_s(scenario.duration_s))}, {"links", links},
                                {"probability", number(fault.link.loss_probability)},
                                {"delay_ms", number(fault.link.delay_ms)}, {"jitter_ms", number(fault.link.jitter_ms)},
                                {"reorder_delay_ms", number(fault.link.reorder_delay_ms)}});
    }
    if (flotilla::fault_class(fault.kind) != flotilla::FaultClass::kProcess) continue;
    process_faults.push_back({{"kind", flotilla::fault_kind_name(fault.kind)}, {"vessel", fault.vessel},
                              {"start_s", number(fault.start_s)},
                              {"end_s", fault.end_s ? number(*fault.end_s) : ordered_json(nullptr)}});
  }
  const flotilla::RealtimeSpec& rt = scenario.firmware.realtime;
  const flotilla::TimingBudget& budget = scenario.firmware.timing_budget;
  const ordered_json info = {
      {"name", scenario.name}, {"duration_s", number(scenario.duration_s)},
      {"control_rate_hz", number(scenario.firmware.control_rate_hz)}, {"vessel_ids", ids},
      {"domain_id", scenario.fleet.domain_id}, {"transport", scenario.fleet.transport}, {"network", scenario.fleet.network},
      {"vessels_per_host", scenario.fleet.vessels_per_host}, {"discovery", scenario.fleet.discovery},
      {"security", scenario.fleet.security},
      {"keys_dir", scenario.fleet.keys_dir.empty() ? ordered_json(nullptr) : ordered_json(scenario.fleet.keys_dir)},
      {"sample_period_s", number(scenario.sample_period_s)}, {"startup_timeout_s", number(scenario.fleet.startup_timeout_s)},
      {"view_port", scenario.shore.view_port}, {"nmea_udp_port", scenario.shore.nmea.udp_port},
      {"realtime", {{"fifo_priority", rt.fifo_priority}, {"comms_fifo_priority", rt.comms_fifo_priority}, {"cpu", rt.cpu},
                    {"lock_memory", rt.lock_memory}, {"warmup_cycles", rt.warmup_cycles}}},
      {"timing_budget", {{"wakeup_p99_vs_cyclictest", number(budget.wakeup_p99_vs_cyclictest)},
                         {"sensor_to_actuator_p99_periods", number(budget.sensor_to_actuator_p99_periods)},
                         {"sensor_to_actuator_p50_vs_dds", number(budget.sensor_to_actuator_p50_vs_dds)},
                         {"max_overruns", budget.max_overruns}, {"max_allocations", budget.max_allocations},
                         {"max_page_faults", budget.max_page_faults}}},
      {"fault_kinds", kinds}, {"process_faults", process_faults}, {"network_faults", network_faults}};
  std::printf("%s\n", info.dump().c_str());
  return std::fflush(stdout) == 0 ? 0 : 1;
}
