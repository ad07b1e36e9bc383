// What crosses between a vessel's comms threads and its control thread. Fixed-size values in
// latest-value mailboxes and bounded event rings (common/rt/latest_value.hpp): no locks, no heap.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "common/rt/latest_value.hpp"
#include "firmware/control/formation_controller.hpp"
#include "firmware/control/formation_schedule.hpp"

namespace flotilla {

// Ticks to nanoseconds, saturating at INT64_MAX instead of a signed overflow (validation bounds
// every seq to the mission first; this keeps any other path defined).
constexpr std::int64_t ticks_to_ns(std::uint64_t ticks, std::int64_t period_ns) noexcept {
  if (period_ns <= 0) return 0;
  const auto max_ticks = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max() / period_ns);
  return ticks > max_ticks ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(ticks) * period_ns;
}

enum class VesselMode : std::uint8_t { kWaiting = 0, kNominal = 1, kDegraded = 2, kFailsafe = 3 };
const char* vessel_mode_name(VesselMode mode) noexcept;

// Why the vessel is in its mode (bits of Telemetry.mode_reasons and ModeTransition.reason).
enum class ModeReason : std::uint32_t {
  kNoMission = 1u << 0,        // no running mission yet (or it stopped)
  kSensorStale = 1u << 1,      // own SensorState older than fleet.sensor_timeout_ms
  kNeighbourLost = 1u << 2,    // fewer neighbours than the mission has vessels - 1
  kControllerFault = 1u << 3,  // the controller refused its input (fault bits in Telemetry)
  kRecovering = 1u << 4,       // own sensor fresh again, not yet for fleet.sensor_recovery_ms: still failsafe
};
constexpr std::uint32_t reason_bit(ModeReason reason) noexcept { return static_cast<std::uint32_t>(reason); }

// Own state from the plant (comms -> control).
struct SensorSample {
  bool valid = false;
  bool mission_running = false;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::int64_t plant_send_ns = 0;
  std::int64_t received_ns = 0;
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  // Lockstep: the tick this step answers (its command and NavState carry it), later than seq when
  // the tick runs on an older sample (the newer one lost or late on its link). Real time: seq.
  std::uint64_t tick = 0;
};

struct NeighbourSample {
  std::int32_t vessel_id = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::int64_t received_ns = 0;
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
};

// The neighbours' latest accepted NavStates (comms -> control).
struct NeighbourSnapshot {
  int count = 0;
  std::array<NeighbourSample, kMaxNeighbours> entries{};
};

// The mission of the last accepted FormationCommand (comms -> control).
struct MissionSnapshot {
  bool valid = false;
  std::uint32_t epoch = 0;
  std::uint8_t state = 0;  // msg::kMission*: 0 waiting, 1 running, 2 stopped
  int vessel_count = 0;
  double duration_s = 0.0;
  ReferenceSpec reference;
  FormationSchedule formation;
};

// One control step's result (control -> comms): the command, the own state for NavState, and
// what Telemetry reports.
struct StepReport {
  std::uint64_t step = 0;
  bool publish_command = false;  // false while waiting: nothing to command
  std::uint64_t sensor_seq = 0;
  std::int64_t sensor_plant_send_ns = 0;
  double stamp_s = 0.0;
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  Vector3 tau_n = Vector3::Zero();
  VesselMode mode = VesselMode::kWaiting;
  std::uint32_t mode_reasons = 0;
  ControllerDiagnostics diagnostics;
  ParameterVector theta_hat = ParameterVector::Zero();
  int neighbour_count = 0;  // heard within nav_timeout
  int obstacle_count = 0;   // silent, kept as obstacles (ExecutiveConfig); their ids follow the fresh ones
  std::array<std::int32_t, kMaxNeighbours> neighbour_ids{};
  std::array<double, kMaxNeighbours> neighbour_age_s{};
  std::uint64_t saturated_steps = 0;  // steps whose tau the firmware saturated, since start
  std::uint64_t reentries = 0;        // shaped re-entries of the law, since start
};

struct ModeTransitionEvent {
  double stamp_s = 0.0;  // the vessel's clock at the step that changed mode (mission time, s)
  VesselMode from = VesselMode::kWaiting;
  VesselMode to = VesselMode::kWaiting;
  std::uint32_t reasons = 0;
};

// What the control thread's real-time set-up was granted (LoopStats::granted bits).
enum RealtimeGrantBits : std::uint8_t {
  kGrantMemoryLocked = 1,
  kGrantFifo = 2,
  kGrantPinned = 4,
  kGrantStackPrefaulted = 8,
};

// Loop timing of the control thread (control -> comms), constant memory.
struct LoopStats {
  std::uint8_t granted = 0;    // RealtimeGrantBits
  std::int16_t fifo_priority = 0;  // granted SCHED_FIFO priority, 0: normal scheduling
  std::int16_t cpu = -1;           // pinned CPU, -1: none
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  double wakeup_latency_max_us = 0.0;
  double compute_total_us = 0.0;
  double compute_max_us = 0.0;
};

using TransitionRing = rt::EventRing<ModeTransitionEvent, 64>;

}  // namespace flotilla
