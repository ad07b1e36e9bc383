// The fleet of processes (fleet: DDS domain and transport, the network, the firmware's link
// timeouts and hysteresis, lockstep and start-up timeouts, phase lock, the fault seed). Every key
// is optional; the keys are read in this order, so the first refusal is the same as ever.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

// domain_id, transport, network, security, keys_dir, discovery.
void read_fleet_network(const Section& section, FleetSpec& spec) {
  constexpr double kMaxDomain = static_cast<double>(kMaxDomainId);
  spec.domain_id = static_cast<std::uint32_t>(optional_number(section, "domain_id", closed(0.0, kMaxDomain), spec.domain_id));
  if (section.has("domain_id") && std::floor(static_cast<double>(spec.domain_id)) != section["domain_id"].number(closed(0.0, kMaxDomain)))
    fail(section.child_path("domain_id"), "not a whole number", "a whole number in [0, " + std::to_string(kMaxDomainId) + "]");
  if (section.has("transport")) {
    spec.transport = section["transport"].choice<std::string>({{"shm", "shm"}, {"udp", "udp"}, {"both", "both"}});
  }
  if (section.has("network")) {
    spec.network = section["network"].choice<std::string>({{"loopback", "loopback"}, {"namespaces", "namespaces"}});
    if (spec.network == "namespaces" && spec.transport == "shm") {
      fail(section.child_path("transport"), "shared memory would bypass the namespaces' network",
           "udp or both (both means udp in namespaces) with fleet.network namespaces");
    }
  }
  if (section.has("security")) spec.security = section["security"].choice<bool>({{"on", true}, {"off", false}});
  if (section.has("keys_dir")) {
    spec.keys_dir = section["keys_dir"].text("a folder path (the fleet's DDS Security keys)");
    if (spec.keys_dir.empty()) fail(section.child_path("keys_dir"), "empty", "a folder path (the fleet's DDS Security keys)");
  }
  if (section.has("discovery")) {
    spec.discovery = section["discovery"].choice<std::string>({{"simple", "simple"}, {"server", "server"}});
    const std::string allowed = "simple, or server with fleet.security off, fleet.transport udp or both, fleet.network loopback";
    if (spec.discovery == "server" && spec.security)
      fail(section.child_path("discovery"), "server with fleet.security on (Fast DDS 2.9.1's discovery server has no DDS Security)", allowed);
    if (spec.discovery == "server" && spec.transport == "shm")
      fail(section.child_path("discovery"), "server with fleet.transport shm (the servers are reached over UDP)", allowed);
    if (spec.discovery == "server" && spec.network == "namespaces")
      fail(section.child_path("discovery"), "server with fleet.network namespaces (not built: the servers listen on loopback)", allowed);
  }
}

// vessels_per_host: a whole number in [1, kMaxVessels], above 1 only on separate hosts.
void read_fleet_hosts(const Section& section, FleetSpec& spec) {
  if (!section.has("vessels_per_host")) return;
  const std::string allowed = "a whole number in [1, " + std::to_string(kMaxVessels) + "]";
  const double n = section["vessels_per_host"].number(closed(1.0, static_cast<double>(kMaxVessels)));
  if (n != std::floor(n)) fail(section.child_path("vessels_per_host"), "not a whole number", allowed);
  spec.vessels_per_host = static_cast<int>(n);
  if (spec.vessels_per_host > 1 && spec.network != "namespaces")
    fail(section.child_path("vessels_per_host"), "hosts are made only with fleet.network namespaces (the network is " + spec.network + ")",
         "1 with fleet.network loopback; " + allowed + " with fleet.network namespaces");
}

// The firmware's links: telemetry rate, timeouts, the stale-sensor action, a silent neighbour's
// prediction, forgetting and obstacle radius.
void read_fleet_links(const Section& section, double control_rate_hz, double period_ms, FleetSpec& spec) {
  spec.telemetry_rate_hz = optional_number(section, "telemetry_rate_hz", closed(0.1, control_rate_hz), spec.telemetry_rate_hz);
  spec.nav_timeout_ms = optional_number(section, "nav_timeout_ms", closed(2.0 * period_ms, 60000.0), std::max(spec.nav_timeout_ms, 2.0 * period_ms));
  spec.sensor_timeout_ms = optional_number(section, "sensor_timeout_ms", closed(2.0 * period_ms, 60000.0), std::max(spec.sensor_timeout_ms, 2.0 * period_ms));
  if (section.has("sensor_stale_action")) {
    spec.sensor_stale_action = section["sensor_stale_action"].choice<std::string>(
        {{"zero_thrust", "zero_thrust"}, {"hold_last_command", "hold_last_command"}});
  }
  spec.hold_last_command_ms = optional_number(section, "hold_last_command_ms", closed(0.0, 10000.0), spec.hold_last_command_ms);
  spec.neighbour_predict_ms = optional_number(section, "neighbour_predict_ms", closed(0.0, 60000.0), spec.neighbour_predict_ms);
  spec.neighbour_forget_s = optional_number(section, "neighbour_forget_s", closed(0.0, 3600.0), spec.neighbour_forget_s);
  spec.obstacle_radius_m = optional_number(section, "obstacle_radius_m", closed(0.1, 100.0), spec.obstacle_radius_m);
  if (section.has("neighbourhood"))
    spec.neighbourhood = section["neighbourhood"].choice<std::string>({{"sensing", "sensing"}, {"all", "all"}});
  spec.neighbourhood_margin_m =
      optional_number(section, "neighbourhood_margin_m", closed(0.5, 100.0), spec.neighbourhood_margin_m);
  if (spec.neighbour_forget_s * 1000.0 < spec.nav_timeout_ms) {
    fail(section.child_path("neighbour_forget_s"),
         format_number(spec.neighbour_forget_s) + " s is shorter than fleet.nav_timeout_ms " + format_number(spec.nav_timeout_ms),
         "[nav_timeout_ms / 1000, 3600]");
  }
}

// Hysteresis, the lockstep and start-up timeouts, phase lock and the fault seed.
void read_fleet_timing(const Section& section, double period_ms, FleetSpec& spec) {
  spec.sensor_recovery_ms = optional_number(section, "sensor_recovery_ms", closed(0.0, 10000.0), spec.sensor_recovery_ms);
  spec.nav_recovery_ms = optional_number(section, "nav_recovery_ms", closed(0.0, 10000.0), spec.nav_recovery_ms);
  spec.lockstep_timeout_ms = optional_number(section, "lockstep_timeout_ms", closed(10.0, 600000.0), spec.lockstep_timeout_ms);
  spec.startup_timeout_s = optional_number(section, "startup_timeout_s", closed(1.0, 3600.0), spec.startup_timeout_s);
  if (section.has("phase_lock")) spec.phase_lock = section["phase_lock"].boolean();
  spec.phase_lock_lead_ms =
      optional_number(section, "phase_lock_lead_ms", closed(-0.25 * period_ms, 0.25 * period_ms), spec.phase_lock_lead_ms);
  spec.phase_lock_stagger_ms =
      optional_number(section, "phase_lock_stagger_ms", closed(0.0, 0.1 * period_ms), spec.phase_lock_stagger_ms);
  spec.max_sample_wait_ms = optional_number(section, "max_sample_wait_ms", closed(0.0, 0.5 * period_ms), spec.max_sample_wait_ms);
  if (section.has("fault_seed")) {
    const double seed = section["fault_seed"].number(closed(0.0, 4294967295.0));
    if (seed != std::floor(seed)) fail(section.child_path("fault_seed"), "not a whole number", "a whole number in [0, 4294967295]");
    spec.fault_seed = static_cast<std::uint64_t>(seed);
  }
}

// A vessel waking before the plant's send must still be waiting when its sample comes, and
// the last one must wake within a quarter period of the send.
void check_phase_lock(const Section& section, const FleetSpec& spec, double period_ms, std::size_t vessel_count) {
  const double latest_ms = spec.phase_lock_lead_ms + static_cast<double>(vessel_count - 1) * spec.phase_lock_stagger_ms;
  if (spec.phase_lock && spec.phase_lock_lead_ms < 0.0 && -spec.phase_lock_lead_ms >= spec.max_sample_wait_ms) {
    fail(section.child_path("phase_lock_lead_ms"),
         "vessels would wake " + format_number(-spec.phase_lock_lead_ms) +
             " ms before the plant's send, beyond fleet.max_sample_wait_ms " + format_number(spec.max_sample_wait_ms),
         "phase_lock_lead_ms > -max_sample_wait_ms");
  }
  if (spec.phase_lock && latest_ms > 0.25 * period_ms) {
    fail(section.child_path("phase_lock_stagger_ms"),
         "vessel " + std::to_string(vessel_count) + " would wake " + format_number(latest_ms) + " ms after the plant's send",
         "phase_lock_lead_ms + (vessels - 1) * phase_lock_stagger_ms <= a quarter period (" +
             format_number(0.25 * period_ms) + " ms)");
  }
}

}  // namespace

FleetSpec read_fleet(const Field& field, double control_rate_hz, std::size_t vessel_count) {
  const Section section(field, {"domain_id", "transport", "network", "vessels_per_host", "security", "keys_dir", "discovery", "telemetry_rate_hz", "nav_timeout_ms", "sensor_timeout_ms",
                                "sensor_stale_action", "hold_last_command_ms", "neighbour_predict_ms", "neighbour_forget_s",
                                "sensor_recovery_ms", "nav_recovery_ms",
                                "obstacle_radius_m", "neighbourhood", "neighbourhood_margin_m",
                                "lockstep_timeout_ms", "startup_timeout_s", "phase_lock", "phase_lock_lead_ms",
                                "phase_lock_stagger_ms", "max_sample_wait_ms", "fault_seed"});
  FleetSpec spec;
  const double period_ms = 1000.0 / control_rate_hz;
  read_fleet_network(section, spec);
  read_fleet_hosts(section, spec);
  read_fleet_links(section, control_rate_hz, period_ms, spec);
  read_fleet_timing(section, period_ms, spec);
  check_phase_lock(section, spec, period_ms, vessel_count);
  return spec;
}

}  // namespace flotilla::scenario_yaml
