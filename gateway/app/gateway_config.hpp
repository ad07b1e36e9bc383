// The gateway's slice of a scenario (architecture.md: each process is handed its own slice, never
// the whole scenario): the mission it commands and records, the fleet checks it judges, the DDS
// settings and the faults of its own endpoint. Plain data, built once from a validated scenario by
// flotilla::gateway_config() (common/config/gateway_slice.hpp); nothing here parses or validates.
// No yaml-cpp, no Fast DDS: everything under gateway/ sees the scenario only through this struct.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

// MetricCheck and FormationSchedule, the types of the results layer's API (evaluate_checks,
// RunRecorder); gateway/ includes nothing of firmware/ but the reference (README.md, Layering).
#include "common/results/run_recorder.hpp"
#include "common/shore_spec.hpp"
#include "firmware/control/reference.hpp"
#include "harness/fault_timeline.hpp"

namespace flotilla::gateway {

// The fleet's DDS and timing settings that the shore side uses (the scenario's `fleet:`).
struct GatewayFleetSettings {
  std::uint32_t domain_id = 0;          // 0..kMaxDomainId (231); --domain replaces it
  std::string transport = "both";       // shm | udp | both; --transport replaces it
  bool network_namespaces = false;      // fleet.network == namespaces: UDP only, each process its own address
  bool discovery_server = false;      // fleet.discovery: server (the fleet's discovery servers' client)
  int vessels_per_host = 1;           // fleet.vessels_per_host (namespaces: the hosts' addresses)
  std::string security_dir;             // fleet.keys_dir when fleet.security is on; empty: security off
  double startup_timeout_s = 30.0;      // gateway start to mission start, at most
  double lockstep_timeout_ms = 5000.0;  // the lockstep's longest wait for a tick (the gateway's stall limit is 4x, >= 30 s)
};

// The faults that concern the gateway's own endpoint.
struct GatewayFaults {
  // The run has network faults somewhere: then every participant, the gateway too, takes the
  // fault-injecting transport (UDP only: shared memory would carry data past the faults).
  bool run_has_network_faults = false;
  // The timeline's network faults on the gateway's outgoing links (other links cut away) and its
  // stop_gateway entries (the plant's truth history is sized for the longest), in file order.
  FaultTimeline timeline;
  std::uint64_t seed = 1;  // fleet.fault_seed: the random streams of the links
};

// One fault of the scenario, as the shore side shows it (the web view's fault timeline).
struct FaultWindow {
  std::string kind;    // fault_kind_name: "partition", "kill_vessel", ...
  double start_s = 0.0;
  double end_s = 0.0;  // the run's end if the fault has none
  std::string target;  // "vessel 2", or "12 links"
};

struct GatewayConfig {
  std::string scenario_name;
  std::string scenario_file;  // the file the scenario was loaded from (metrics.json's info)
  bool lockstep = false;      // the run's clock: lockstep (true) or real time

  double duration_s = 120.0;      // mission length, simulated seconds
  double sample_period_s = 0.5;   // trajectory.csv rows
  double control_rate_hz = 100.0; // firmware.control_rate_hz: tick k is at t = k / rate
  int vessel_count = 0;           // vessel ids 1..vessel_count (1..kMaxVessels)
  // Per vessel (index 0: vessel 1), how many neighbours its Telemetry must show before the mission
  // starts: vessel_count - 1, or fewer with a limited neighbourhood (common/config/gateway_slice.hpp).
  std::vector<int> expected_neighbours;

  ReferenceSpec reference;               // p_od(t), for eta_d of the rows and the FormationCommand
  FormationSchedule formation;           // offsets and scheduled formation changes
  std::vector<MetricCheck> fleet_checks; // the scenario's checks.fleet, judged on metrics.json

  GatewayFleetSettings fleet;
  GatewayFaults faults;
  ShoreSpec shore;  // the geodetic origin, NMEA output and AIS identities (the scenario's `shore:`)
  std::vector<FaultWindow> fault_windows;  // every fault of the scenario, in file order
};

}  // namespace flotilla::gateway
