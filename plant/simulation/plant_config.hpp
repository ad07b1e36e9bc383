// The plant's slice of a scenario: exactly what flotilla-plant needs, as plain data (no yaml, no
// DDS). Built once, from the validated scenario, by plant_config() (common/config/plant_slice.hpp);
// nothing in plant/ sees the whole scenario. Units and ranges are the scenario's (configs/paper.yaml,
// common/config/README.md), validated there at load.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/rt/realtime_setup.hpp"
#include "harness/fault_timeline.hpp"
#include "model/actuators.hpp"
#include "model/disturbance.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {

// One vessel in the water: its id (1..N, in file order) and where it starts.
struct PlantVesselSpec {
  std::int32_t id = 0;
  Pose initial_pose = Pose::Zero();                      // x_m, y_m, heading_rad
  BodyVelocity initial_velocity = BodyVelocity::Zero();  // surge_mps, sway_mps, yaw_rate_radps
};

// Seeded Gaussian noise on the SensorState only (plant.sensor_noise); all zero: off.
struct PlantSensorNoise {
  std::uint32_t seed = 1;
  double position_std_m = 0.0;
  double heading_std_rad = 0.0;
  double velocity_std_mps = 0.0;
  double yaw_rate_std_radps = 0.0;
  bool enabled() const { return position_std_m > 0 || heading_std_rad > 0 || velocity_std_mps > 0 || yaw_rate_std_radps > 0; }
};

// What the plant process asks of the machine (plant.realtime), per thread, for the chosen clock.
struct PlantRealtime {
  rt::RealtimeRequest loop;   // the loop thread, raised once the participant exists
  rt::RealtimeRequest comms;  // set before the participant: Fast DDS's threads inherit it (lockstep: normal)
};

// The fleet's DDS settings as the plant uses them (fleet.*).
struct PlantDdsConfig {
  std::uint32_t domain_id = 0;       // 0..kMaxDomainId (231)
  std::string transport = "both";    // shm | udp | both
  std::string security_dir;          // DDS Security's key folder (identity "plant"); empty: off
  bool network_namespaces = false;   // fleet.network: namespaces (UDP on the namespace's own address)
  bool discovery_server = false;     // fleet.discovery: server (the fleet's discovery servers' client)
  int vessels_per_host = 1;          // fleet.vessels_per_host (namespaces: the hosts' addresses)
  double lockstep_timeout_ms = 5000.0;  // lockstep: longest wait for a tick's commands
  std::uint64_t fault_seed = 1;      // the network faults' random streams, per link
  // Any network fault anywhere in the run: every participant then sends through the
  // fault-injecting transport (UDP only), even if none of the faults is on the plant's links.
  bool run_has_network_faults = false;
};

struct PlantConfig {
  std::vector<PlantVesselSpec> vessels;  // 1..16
  VesselParameters vessel_model;
  DisturbanceSpec disturbance;

  double step_hz = 1000.0;               // RK4 step of the water, an integer multiple of control_rate_hz
  double actuator_watchdog_ms = 200.0;   // thrust zeroed after this long without a command
  PlantSensorNoise sensor_noise;
  ActuatorLimits actuators;              // plant.actuators
  StateBounds state_bounds;              // plant.state_bounds: beyond them a vessel is lost
  PlantRealtime realtime;

  double control_rate_hz = 100.0;  // SensorState rate (firmware.control_rate_hz)
  double duration_s = 120.0;       // mission length
  bool lockstep = false;           // the clock: lockstep (true) or real time

  PlantDdsConfig dds;
  // The timeline's entries the plant acts on, in file order: the sensor and actuator faults, the
  // network faults on links from or to the plant, and the stop_gateway entries (they size the
  // truth history kept for a rejoining gateway, dds::truth_history_depth).
  FaultTimeline faults;
};

}  // namespace flotilla
