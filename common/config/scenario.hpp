// A scenario: everything one run needs, as plain structs of the pure libraries. Filled and
// validated once, at load, by load_scenario() (scenario_loader.hpp); nothing here parses.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/results/metric_check.hpp"
#include "common/shore_spec.hpp"
#include "harness/fault_timeline.hpp"
#include "firmware/control/formation_controller.hpp"
#include "firmware/control/formation_schedule.hpp"
#include "model/actuators.hpp"
#include "model/disturbance.hpp"
#include "model/vessel_dynamics.hpp"
#include "plant/simulation/plant_config.hpp"

namespace flotilla {

struct VesselSpec {
  std::int32_t id = 0;                  // 1..N, in file order
  Vector2 offset_m = Vector2::Zero();   // formation offset l_i
  Pose initial_pose = Pose::Zero();     // x_m, y_m, heading_rad
  BodyVelocity initial_velocity = BodyVelocity::Zero();
};

// Real-time set-up of a vessel's control thread (firmware.realtime). Each request falls back
// with a warning where the machine refuses it.
struct RealtimeSpec {
  bool lock_memory = true;        // mlockall, each page as first touched (the runtime whole at once)
  int fifo_priority = 80;         // SCHED_FIFO priority 1..99; 0: normal scheduling
  int comms_fifo_priority = 60;   // the DDS and comms threads (below the loop); 0: normal scheduling
  int cpu = -1;                   // CPU to pin the control thread to; -1: none
  int comms_cpu = -1;             // CPU to pin the DDS and comms threads to; -1: none
  double prefault_stack_kib = 256.0;
  int warmup_cycles = 100;        // timing, allocations and page faults are counted after these
  bool lock_all_pages = false;    // mlockall's plain form: every page mapped resident (the old way, a baseline)
};

// What `tools/flotilla timing` judges a real-time run against (firmware.timing_budget).
struct TimingBudget {
  double wakeup_p99_vs_cyclictest = 1.5;       // each vessel's wake-up p99 <= this x cyclictest's p99
  double sensor_to_actuator_p99_periods = 1.0;  // sensor-to-actuator p99 <= this many control periods
  double sensor_to_actuator_p50_vs_dds = 2.0;   // its p50 <= this x (bare DDS round trip p50 + compute p50)
  int max_overruns = 0;
  int max_allocations = 0;                      // in each control thread after warm-up
  int max_page_faults = 0;                      // minor + major, in each control thread after warm-up
};

// The sampled-data law of the vessel computers (control-law.md section 5).
struct FirmwareSpec {
  RealtimeSpec realtime;
  TimingBudget timing_budget;
  double control_rate_hz = 100.0;
  // The scenario's controller with the firmware's virtual control, its output limits (those of
  // plant.actuators), its adaptation's anti-windup and its re-entry (firmware.adaptation,
  // firmware.reentry; control-law.md section 6).
  ControllerConfig controller;
  double checkpoint_max_age_s = 30.0;  // a restarted vessel's Theta_hat checkpoint older than this is not used
  // Each vessel records its executive's inputs and outputs per tick (firmware.record_ticks), for
  // bit-exact replay (tools/flotilla replay).
  bool record_ticks = true;
  // Where the checkpoints' fsyncs run (firmware.durable_writes): "writer_thread" (normal priority),
  // or "transmit_thread", the measured baseline of the timing report only.
  std::string durable_writes = "writer_thread";
};

using SensorNoiseSpec = PlantSensorNoise;  // plant.sensor_noise, as the plant's slice holds it

struct PlantSpec {
  RealtimeSpec realtime{true, 70, 60, -1, -1, 256.0, 0};  // the plant's loop thread (the water must not be starved)
  double step_hz = 1000.0;  // fixed integration step of the plant (RK4)
  double actuator_watchdog_ms = 200.0;  // a vessel's thrust is zeroed when its commands stop this long
  SensorNoiseSpec sensor_noise;
  ActuatorLimits actuators;  // plant.actuators; the firmware saturates its output to the same limits
  StateBounds state_bounds;  // plant.state_bounds: beyond them a vessel is lost
};

// The fleet of processes: DDS, timeouts, telemetry. Optional in the file; these are the defaults.
struct FleetSpec {
  std::uint32_t domain_id = 0;
  std::string transport = "both";      // shm | udp | both
  // loopback: every process on 127.0.0.1. namespaces: each process in its own network namespace
  // with its own address (tools/netns/README.md), UDP only; network faults (faults:) are then
  // applied to the real packets by nftables (loss, partition) and tc netem (delay), not by the
  // fault-injecting DDS transport.
  std::string network = "loopback";
  // namespaces: how many vessels share one network host (vessels in id order, hosts flt<D>-h<k>;
  // the plant and the gateway always on hosts of their own). 1: every vessel its own host.
  int vessels_per_host = 1;
  // simple: every participant announces itself to the fleet's others (unicast peers). server: the
  // launcher starts the fleet's two Fast DDS discovery servers (tools/launcher/discovery.py) and
  // every process discovers through them; UDP on loopback, security off (Fast DDS 2.9.1's
  // discovery server has no DDS Security).
  std::string discovery = "simple";
  // DDS Security (tools/security/README.md): every participant authenticated by the fleet's CA,
  // allowed only its own topics and partitions, discovery and data encrypted. keys_dir: the
  // fleet's key folder (made by tools/security/make_fleet_pki.py); empty: tools/flotilla makes
  // one under the run's folder and hands it to every process with --security-dir.
  bool security = true;
  std::string keys_dir;
  double telemetry_rate_hz = 5.0;
  double nav_timeout_ms = 100.0;       // a neighbour unheard this long is lost: degraded
  double sensor_timeout_ms = 50.0;     // own sensor data older than this: failsafe
  // Hysteresis: a vessel leaves failsafe (degraded) only once its own sensor (that neighbour) has
  // been fresh again for this long.
  double sensor_recovery_ms = 200.0;
  double nav_recovery_ms = 500.0;
  // In failsafe for stale sensor data: "zero_thrust" at once, or "hold_last_command" (the last
  // command before the failsafe, for hold_last_command_ms of staleness, then zero thrust).
  std::string sensor_stale_action = "zero_thrust";
  double hold_last_command_ms = 200.0;
  // A neighbour silent beyond nav_timeout_ms stays as an obstacle (collision avoidance only): its
  // last state dead-reckoned for neighbour_predict_ms, then held, until neighbour_forget_s.
  double neighbour_predict_ms = 1000.0;
  double neighbour_forget_s = 30.0;
  double obstacle_radius_m = 2.0;  // such an obstacle repels within this radius only
  // With the local potential, "sensing": a vessel hears only the vessels near it (the sensing
  // radius plus neighbourhood_margin_m; firmware/executive/neighbourhood.hpp), by a filter in the
  // middleware; "all": every vessel. With the global potential every vessel, whichever is set.
  std::string neighbourhood = "sensing";
  double neighbourhood_margin_m = 3.0;
  double lockstep_timeout_ms = 5000.0; // lockstep: the plant's longest wait for a tick; a vessel waits half for its neighbours
  bool phase_lock = true;              // real time: vessels' deadlines follow the plant's sensor stream (false: free-running)
  double phase_lock_lead_ms = -0.3;    // wake this long after the plant sends (negative: before, then wait for the sample)
  // Vessel i (from 1) wakes a further (i - 1) x this later: the plant sends the vessels' samples
  // one after the other, and the vessels share this machine's CPUs (released all at one instant
  // they would delay each other's wake-up).
  double phase_lock_stagger_ms = 0.1;
  double max_sample_wait_ms = 2.0;     // real time: a cycle waits at most this long for its sample (0: never)
  double startup_timeout_s = 30.0;     // launch to mission start, at most
  std::uint64_t fault_seed = 1;        // the random streams of the network faults (faults:), per link
};

struct Scenario {
  std::string source_path;  // the file it was loaded from
  std::string name;
  double duration_s = 120.0;
  double sample_period_s = 0.5;  // trajectory.csv rows
  VesselParameters vessel_model;
  DisturbanceSpec disturbance;
  ReferenceSpec reference;
  std::vector<VesselSpec> vessels;
  FormationSchedule formation;  // the vessels' offsets, then the scheduled formation changes
  ControllerConfig controller;  // the continuous-time law (reproduction, continuous mode)
  ParameterVector theta_hat_initial = ParameterVector::Zero();
  FirmwareSpec firmware;
  PlantSpec plant;
  FleetSpec fleet;
  ShoreSpec shore;
  FaultTimeline faults;  // faults injected on purpose (fault_timeline.hpp); empty: none
  std::vector<MetricCheck> continuous_checks;  // reproduce --mode continuous
  std::vector<MetricCheck> sampled_checks;     // reproduce --mode sampled
  std::vector<MetricCheck> fleet_checks;       // flotilla run (the fleet of processes)
};

}  // namespace flotilla
