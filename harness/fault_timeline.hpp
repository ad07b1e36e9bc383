// The fault timeline of a scenario (the optional top-level key `faults`, README.md): what is broken
// on purpose, where, from when to when, and how hard. Pure data of fixed capacity, filled and
// validated once, at load, by load_scenario(); nothing here parses, and nothing here applies a
// fault (the launcher, the plant and each process's fault table do, at these times).
//
// Times are mission seconds: t = 0 at mission start, the clock of formation_changes.at_s, in both
// clocks (lockstep: simulated time; real time: the mission clock the plant publishes).
// A fault is active on [start_s, end_s); without end_s, until the end of the run.
#pragma once

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "common/fleet_capacity.hpp"
#include "harness/link_faults.hpp"

namespace flotilla {

inline constexpr std::size_t kMaxFaults = 32;  // entries of one timeline
inline constexpr std::int32_t kMaxFaultVessels = kMaxVessels;  // the loader's fleet capacity (checked there)

enum class FaultKind : std::uint8_t {
  // Network, per directed link (a dds::faults::LinkFaultSpec while active).
  kLoss,         // loss: independent loss, params.probability
  kBurstyLoss,   // bursty_loss: Gilbert-Elliott chain
  kDelay,        // delay: delay_ms +- jitter_ms
  kDuplicate,    // duplicate: params.probability
  kReorder,      // reorder: params.probability, params.delay_ms (hold-back)
  kPartition,    // partition: every message dropped
  // Processes, by the launcher.
  kKillVessel,    // kill_vessel: SIGKILL at start_s; restarted at end_s if given, else never
  kFreezeVessel,  // freeze_vessel: SIGSTOP at start_s, SIGCONT at end_s (end_s required)
  kKillPlant,     // kill_plant: SIGKILL at start_s; restarted at end_s if given, else never
  kFreezePlant,   // freeze_plant: SIGSTOP at start_s, SIGCONT at end_s (end_s required)
  kStopGateway,   // stop_gateway: the gateway SIGKILLed at start_s, restarted at end_s (required)
  // Sensors and actuators of one vessel, by the plant.
  kSensorDropout,     // sensor_dropout: no sensor samples sent to the vessel
  kSensorFreeze,      // sensor_freeze: the sample of start_s sent again and again (fresh stamps)
  kSensorNoiseBurst,  // sensor_noise_burst: extra zero-mean Gaussian noise on the samples
  kSensorBias,        // sensor_bias: a constant offset on the measured pose
  kThrusterLost,      // thruster_lost: one axis of the vessel's thrust is zero
  kThrusterLimit,     // thruster_limit: one axis clamped to +-max_abs
};
inline constexpr std::size_t kFaultKindCount = 17;
static_assert(static_cast<std::size_t>(FaultKind::kThrusterLimit) + 1 == kFaultKindCount);

enum class FaultClass : std::uint8_t { kNetwork, kProcess, kSensorActuator };

// The snake_case name of the kind in a scenario file.
constexpr const char* fault_kind_name(FaultKind kind) {
  constexpr std::array<const char*, kFaultKindCount> kNames{
      "loss",          "bursty_loss",   "delay",         "duplicate",          "reorder",
      "partition",     "kill_vessel",   "freeze_vessel", "kill_plant",         "freeze_plant",
      "stop_gateway",  "sensor_dropout", "sensor_freeze", "sensor_noise_burst", "sensor_bias",
      "thruster_lost", "thruster_limit"};
  return kNames[static_cast<std::size_t>(kind)];
}

constexpr FaultClass fault_class(FaultKind kind) {
  if (kind <= FaultKind::kPartition) return FaultClass::kNetwork;
  if (kind <= FaultKind::kStopGateway) return FaultClass::kProcess;
  return FaultClass::kSensorActuator;
}

// A freeze must end (a process stopped for ever would only hang the run), and so must a lost
// gateway (the gateway ends the mission and writes its record: a restarted one rejoins it); every
// other kind may last to the end of the run.
constexpr bool fault_needs_end(FaultKind kind) {
  return kind == FaultKind::kFreezeVessel || kind == FaultKind::kFreezePlant || kind == FaultKind::kStopGateway;
}

// Endpoints of network links: the same numbers as the DDS participant ids
// (common/dds/participant.hpp: kPlantParticipantId, kGatewayParticipantId, vessel_participant_id),
// so that a link goes straight into a dds::faults::FaultTable (tests/unit/fault_timeline_test.cpp
// checks that they agree).
inline constexpr std::int32_t kFaultEndpointPlant = 0;
inline constexpr std::int32_t kFaultEndpointGateway = 1;
constexpr std::int32_t fault_endpoint_of_vessel(std::int32_t vessel_id) { return 1 + vessel_id; }
inline constexpr std::int32_t kFaultEndpointCount = 2 + kMaxFaultVessels;

// A set of directed links source -> destination, as a bit matrix (no link from an endpoint to itself).
struct LinkSet {
  std::array<std::bitset<kFaultEndpointCount>, kFaultEndpointCount> destinations_of{};  // [s][d]: link s -> d

  static constexpr bool valid(std::int32_t endpoint) { return endpoint >= 0 && endpoint < kFaultEndpointCount; }
  void add(std::int32_t source, std::int32_t destination) {
    destinations_of[static_cast<std::size_t>(source)].set(static_cast<std::size_t>(destination));
  }
  bool contains(std::int32_t source, std::int32_t destination) const {
    return valid(source) && valid(destination) &&
           destinations_of[static_cast<std::size_t>(source)].test(static_cast<std::size_t>(destination));
  }
  std::size_t count() const {
    std::size_t n = 0;
    for (const auto& row : destinations_of) n += row.count();
    return n;
  }
  bool empty() const { return count() == 0; }
};

enum class ThrusterAxis : std::uint8_t { kSurge, kSway, kYaw };

// Extra sensor noise while a sensor_noise_burst is active, added to plant.sensor_noise.
struct SensorNoiseBurst {
  double position_std_m = 0.0;      // [0, 10], each of x and y
  double heading_std_rad = 0.0;     // [0, 1]
  double velocity_std_mps = 0.0;    // [0, 10], surge and sway
  double yaw_rate_std_radps = 0.0;  // [0, 10]
};

// A constant offset on the measured pose (earth frame) while a sensor_bias is active.
struct SensorBias {
  double x_m = 0.0;          // [-1e4, 1e4]
  double y_m = 0.0;          // [-1e4, 1e4]
  double heading_rad = 0.0;  // [-pi, pi]
};

// One fault. Only the members of its kind's class are set; the others keep their defaults.
struct FaultSpec {
  FaultKind kind = FaultKind::kLoss;
  double start_s = 0.0;         // [0, duration_s)
  std::optional<double> end_s;  // (start_s, duration_s]; absent: to the end of the run (a kill: no restart)

  // Network kinds: the directed links and what happens on them. Each kind sets only its own
  // fields of `link` (loss: loss_probability; bursty_loss: gilbert_elliott and the chain; delay:
  // delay_ms, jitter_ms; duplicate: duplicate_probability; reorder: reorder_*; partition:
  // partition), so faults of different kinds active on one link at once merge field by field.
  LinkSet links;
  dds::faults::LinkFaultSpec link;

  // kill_vessel, freeze_vessel and the sensor and actuator kinds: the vessel id, 1..N (else 0).
  std::int32_t vessel = 0;

  SensorNoiseBurst noise;                    // sensor_noise_burst
  SensorBias bias;                           // sensor_bias
  ThrusterAxis axis = ThrusterAxis::kSurge;  // thruster_lost, thruster_limit
  double max_abs_n_or_nm = 0.0;              // thruster_limit: N (surge, sway) or N m (yaw), [0, 1e6]

  // The end of the active interval in a run of `duration_s`.
  double effective_end_s(double duration_s) const { return end_s ? *end_s : duration_s; }
  // Active at mission time t_s: in [start_s, end_s).
  bool active_at(double t_s, double duration_s) const { return t_s >= start_s && t_s < effective_end_s(duration_s); }
};

// The faults of one run, in file order (any order of start times).
struct FaultTimeline {
  std::array<FaultSpec, kMaxFaults> faults{};
  std::size_t count = 0;

  bool empty() const { return count == 0; }
  const FaultSpec* begin() const { return faults.data(); }
  const FaultSpec* end() const { return faults.data() + count; }
  const FaultSpec& operator[](std::size_t k) const { return faults[k]; }
};

// The longest stop_gateway of a timeline (end_s - start_s; 0 without one): how much ground truth
// the plant must keep for a rejoining gateway (dds::truth_history_depth).
// True if the timeline holds a network fault (loss, delay, partition ...).
inline bool has_network_faults(const FaultTimeline& timeline) {
  for (const FaultSpec& f : timeline)
    if (fault_class(f.kind) == FaultClass::kNetwork) return true;
  return false;
}

inline double longest_gateway_outage_s(const FaultTimeline& timeline) {
  double longest = 0.0;
  for (const FaultSpec& f : timeline) {
    if (f.kind == FaultKind::kStopGateway && f.end_s && *f.end_s - f.start_s > longest) longest = *f.end_s - f.start_s;
  }
  return longest;
}

}  // namespace flotilla
