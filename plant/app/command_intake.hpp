// The read phase of the plant's loop: every vessel's pending ActuatorCommands (validated by
// PlantComms) judged for the clock and applied to the water through the actuator faults.
//   real time: every command not older than the last one taken, applied at once (zero-order hold);
//   lockstep:  only those answering the tick; with network faults on the vessels' links to the
//              plant, each judged by its link at simulated time (harness/lockstep_link_faults.hpp):
//              lost (the held command stays) or applied that many ticks later, unless a newer one is
//              applied by then.
// Before that, each command is screened (plant/simulation/command_screen.hpp): the id and a finite
// thrust (PlantComms), then the sensor_seq it answers must be one this plant sent to that vessel
// among the last SentSamples::kWindow ticks, and not older than the last taken (real time) or
// the tick's (lockstep). Refusals are counted per vessel and cause, logged the first time each
// cause happens for a vessel, and summed up at the end (log_rejections). A command asking more
// than plant.actuators is saturated by the vessel's actuators, counted in
// PlantTruth.commands_saturated, and logged once per vessel.
// Commands of vessels still waiting, and any after the mission, are taken and dropped. Also keeps
// each vessel's sensor-to-actuator latency (ActuatorLatency) and writes it as JSON.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "harness/lockstep_link_faults.hpp"
#include "harness/sensor_actuator_faults.hpp"
#include "plant/comms/plant_comms.hpp"
#include "plant/simulation/actuator_latency.hpp"
#include "plant/simulation/command_screen.hpp"
#include "plant/simulation/fleet_plant.hpp"
#include "plant/simulation/plant_config.hpp"

namespace flotilla::plant {

class CommandIntake {
 public:
  // `faults` (may be null): the actuator faults applied to every command. `config` must outlive this.
  CommandIntake(const PlantConfig& config, FleetPlant& plant, PlantComms& comms, SensorActuatorFaults* faults);

  // Real time: takes every pending command; `now_s` on the watchdog's (wall) clock.
  void take_realtime(double now_s);
  // Lockstep: takes every pending command, applies those answering `tick`; returns how many
  // vessels answered it (whatever their link then does to the command).
  std::size_t take_lockstep(long long tick);
  // Lockstep: the ids of the vessels whose command for `tick` has not been taken, "3, 17".
  std::string unanswered(long long tick) const;
  bool answered(std::size_t index, long long tick) const { return last_command_seq_[index] >= tick; }
  // Before or after the mission: takes every pending command and drops it.
  void discard();
  // Lockstep with network faults: the commands their link delays to `tick`.
  void apply_late_commands(long long tick);

  // SensorState `seq` of vessel `index` was sent (running mission), at CLOCK_REALTIME now.
  void on_sample_sent(std::size_t index, std::uint64_t seq);
  // Lockstep network faults on the links into the plant (null without them).
  const LockstepLinkFaults* lockstep_faults() const { return lockstep_faults_.get(); }
  // Sensor-to-actuator latency per vessel as JSON (tools/flotilla timing reads it).
  bool write_latency_report(const std::string& path, bool lockstep, long rss_kib);
  // Refused commands of vessel `index`, by cause.
  const RejectTally& rejects(std::size_t index) const { return rejects_[index]; }
  // At the end: one log line per vessel, its refused, saturated and applied commands.
  void log_rejections() const;

 private:
  enum class Take { kRealtime, kLockstep, kDiscard };
  struct LateCommand {
    long long apply_tick = 0;
    long long seq = 0;
    Vector3 tau = Vector3::Zero();
  };
  std::size_t take(Take how, double now_s, long long tick);
  // True if the command is to be applied now (lockstep: not lost or delayed by its link).
  bool through_link(std::size_t index, const ReceivedCommand& command, long long tick);
  void apply(std::size_t index, long long seq, const Vector3& tau, double now_s);
  // Counts a refused command of vessel `index`; the first of each cause is logged.
  void refuse(std::size_t index, RejectReason reason, long long sensor_seq);

  FleetPlant& plant_;
  PlantComms& comms_;
  SensorActuatorFaults* faults_;
  std::unique_ptr<LockstepLinkFaults> lockstep_faults_;
  std::vector<std::vector<LateCommand>> late_commands_;  // per vessel
  std::vector<long long> last_command_seq_;
  std::vector<long long> last_applied_seq_;
  std::vector<ActuatorLatency> latency_;
  bool lockstep_;
  std::vector<SentSamples> sent_;       // per vessel
  std::vector<RejectTally> rejects_;    // per vessel
  std::vector<bool> saturation_logged_; // per vessel
};

}  // namespace flotilla::plant
